#pragma once
// ttbot-bench stage of the 3-D racket pose: one 3-camera frame set of racket masks.

#include "app/bench_measure.h"

namespace ttbot::bench {

Result BenchRacketPose(double seconds);

}  // namespace ttbot::bench
