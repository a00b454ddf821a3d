#pragma once
// ttbot-bench stages of the striking pipeline (issue 3): flight prediction with the striking-point
// set, racket hitting state, racket IK, plan checks and the whole replan of StrikePlanner, on ball
// states of real served flights (the world's truth at 200 Hz); and the simulated opponent's
// Update per physics step through its strokes.

#include "app/bench_measure.h"

namespace ttbot::bench {

Result BenchPrediction(double seconds);
Result BenchHittingState(double seconds);
Result BenchRacketIk(double seconds);
Result BenchPlanCheck(double seconds);
Result BenchReplan(double seconds);
Result BenchOpponent(double seconds);

}  // namespace ttbot::bench
