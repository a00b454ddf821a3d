#pragma once
// ttbot-bench stages of perception: triangulation of one 4-camera ball frame set.

#include "app/bench_measure.h"

namespace ttbot::bench {

Result BenchTriangulation(double seconds);

}  // namespace ttbot::bench
