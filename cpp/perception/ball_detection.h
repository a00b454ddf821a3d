#pragma once
// One ball candidate in one camera frame: what a detector (perception/ball_detector.h, on images)
// or the fast vision mode (imaging/projected_ball_camera.h, truth projected with noise) reports.

#include <Eigen/Core>

namespace ttbot::perception {

struct BallDetection {
  Eigen::Vector2d pixel = Eigen::Vector2d::Zero();  ///< sub-pixel centre, distorted image [pixel]
  double radius_px = 0.0;                           ///< apparent radius [pixel]
  double score = 0.0;                               ///< confidence in [0, 1]
};

}  // namespace ttbot::perception
