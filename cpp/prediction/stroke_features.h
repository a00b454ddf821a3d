#pragma once
// The target predictor's inputs at one racket frame (gp_target_model_t.FEATURES_STROKE), in the
// order of ttbot.dataset.loader.FEATURES, world frame, unstandardised:
//   racket centre (3) [m], racket velocity (3) [m/s], racket normal (3), ball position (3) [m],
//   ball velocity (3) [m/s].
// The training samples are made of the same quantities as perception publishes them
// (TT_OPPONENT_RACKET, and the latest TT_BALL_STATE at or before the racket frame), so the robot
// fills these from the same values (robot/robot.h).

#include "prediction/target_predictor.h"

namespace ttbot::prediction {

inline constexpr int kStrokeFeatures = 15;

/// Writes obs's FEATURES_STROKE vector to out[0..14]. False (out untouched) without a racket
/// or a ball: then there is no input to predict from.
inline bool StrokeFeatures(const TargetObservation& obs, double* out) {
  if (!obs.has_racket || !obs.has_ball) return false;
  const Eigen::Vector3d* parts[5] = {&obs.racket_center, &obs.racket_velocity, &obs.racket_normal, &obs.ball_pos,
                                     &obs.ball_vel};
  for (int p = 0; p < 5; ++p)
    for (int i = 0; i < 3; ++i) out[3 * p + i] = (*parts[p])[i];
  return true;
}

}  // namespace ttbot::prediction
