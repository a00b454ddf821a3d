#pragma once
// ttbot-bench stages of perception: triangulation of one 4-camera ball frame set; one
// BallFilter::Update (with or without the spin state).

#include <string>

#include "app/bench_measure.h"

namespace ttbot::bench {

Result BenchTriangulation(double seconds);
Result BenchBallFilter(const std::string& name, double seconds, bool spin);

}  // namespace ttbot::bench
