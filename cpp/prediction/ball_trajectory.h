#pragma once
// Types shared by flight prediction, striking-point selection and planning.

#include <Eigen/Core>

namespace ttbot::prediction {

/// The ball at one instant of a predicted (or measured) flight, world frame.
struct BallSample {
  double t = 0.0;                                    ///< [s], clock of the ball state
  Eigen::Vector3d pos = Eigen::Vector3d::Zero();     ///< [m]
  Eigen::Vector3d vel = Eigen::Vector3d::Zero();     ///< [m/s]
  Eigen::Vector3d spin = Eigen::Vector3d::Zero();    ///< [rad/s]
};

/// A prospective striking point h = (p, v, t) of the striking-point paper (eq. 1): where and
/// when the racket could meet the ball, and the ball's velocity there.
struct StrikingPoint {
  double t = 0.0;                                 ///< [s]
  Eigen::Vector3d pos = Eigen::Vector3d::Zero();  ///< p [m]
  Eigen::Vector3d vel = Eigen::Vector3d::Zero();  ///< v [m/s], incoming ball velocity
  /// Predicted spin there [rad/s] (not part of h; the racket hitting state needs it: the
  /// table bounce alone gives ~100 rad/s of topspin, which changes the return by decimetres).
  Eigen::Vector3d spin = Eigen::Vector3d::Zero();
};

}  // namespace ttbot::prediction
