#pragma once
// ttbot-bench stages of opponent-racket perception: rendering one opponent-camera frame, and one
// racket CRF tracker update (forward step + racket mask) on such frames.

#include "app/bench_measure.h"

namespace ttbot::bench {

Result BenchRenderOpponentCamera(double seconds);
Result BenchRacketCrfUpdate(double seconds);
Result BenchRacketFrameset(double seconds);

}  // namespace ttbot::bench
