#pragma once
// ttbot-bench stages of perception: triangulation of one 4-camera ball frame set; one
// BallFilter::Update (with or without the spin state); rendering and ball detection of one
// ball-camera frame; the whole ball frame set (4 detections, triangulation, filter update).

#include <string>

#include "app/bench_measure.h"

namespace ttbot::bench {

Result BenchTriangulation(double seconds);
Result BenchBallFilter(const std::string& name, double seconds, bool spin);
Result BenchRenderBallCamera(double seconds);
Result BenchDetectBallRoi(double seconds);
Result BenchDetectBallAcquire(double seconds);
Result BenchDetectBall(double seconds);
Result BenchBallFrameset(double seconds);

}  // namespace ttbot::bench
