#pragma once
// The target predictor's inputs at one racket frame, world frame, unstandardised:
//   FEATURES_STROKE (gp_target_model_t), the order of ttbot.dataset.loader.FEATURES: racket
//   centre (3) [m], racket velocity (3) [m/s], racket normal (3), ball position (3) [m], ball
//   velocity (3) [m/s];
//   FEATURES_STROKE_SWING: those 15 and the time since perception saw the swing start [s]
//   (NaN before a swing is seen: the predictor answers with its prior then).
// The training samples are made of the same quantities as perception publishes them
// (TT_OPPONENT_RACKET, and the latest TT_BALL_STATE at or before the racket frame), so the robot
// fills these from the same values (robot/robot.h).

#include <limits>

#include "prediction/target_predictor.h"

namespace ttbot::prediction {

inline constexpr int kStrokeFeatures = 15;
inline constexpr int kStrokeSwingFeatures = 16;
inline constexpr int kMaxTargetInputs = 16;
/// gp_target_model_t.FEATURES_* (kept here: prediction/ does not see LCM types).
inline constexpr int kFeaturesStroke = 1, kFeaturesStrokeSwing = 2;

/// Inputs of a feature set (0: not a known set).
inline int FeatureSetInputs(int feature_set) {
  return feature_set == kFeaturesStroke ? kStrokeFeatures : feature_set == kFeaturesStrokeSwing ? kStrokeSwingFeatures : 0;
}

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

/// Writes the inputs of `feature_set` to out[0..n-1] and returns n; 0 (out untouched) without a
/// racket or a ball.
inline int TargetInputs(const TargetObservation& obs, int feature_set, double* out) {
  if (!StrokeFeatures(obs, out)) return 0;
  if (feature_set != kFeaturesStrokeSwing) return kStrokeFeatures;
  out[kStrokeFeatures] = obs.has_swing ? obs.time_since_swing : std::numeric_limits<double>::quiet_NaN();
  return kStrokeSwingFeatures;
}

}  // namespace ttbot::prediction
