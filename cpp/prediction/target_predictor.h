#pragma once
// Where the opponent's stroke will send the ball: a distribution over the target point on the
// robot's virtual hitting plane (the anticipation paper's target prediction, ALGORITHMS.md part A),
// from what perception sees during the stroke. X is the target's horizontal coordinate on the
// plane (world y), Z its height (world z); the two are predicted separately, each with a mean and
// a variance, as in the paper.
//
// The robot asks its TargetPredictor at every racket frame while an incoming ball is open and
// hands the answer to the preparation policy (prediction/gp_target_predictor.h: the GP one).
// NoTargetPredictor, the default until a model arrives, reports none. Implementations must not
// allocate or block in Predict (it runs in the racket tick).

#include <cstdint>

#include <Eigen/Core>

namespace ttbot::prediction {

/// What the robot observes of the opponent's stroke at one racket frame.
struct TargetObservation {
  double t = 0.0;  ///< exposure time of the racket frame [s]
  bool has_racket = false;
  Eigen::Vector3d racket_center = Eigen::Vector3d::Zero();    ///< [m]
  Eigen::Vector3d racket_normal = -Eigen::Vector3d::UnitX();
  Eigen::Vector3d racket_velocity = Eigen::Vector3d::Zero();  ///< [m/s]
  double racket_confidence = 0.0;
  bool has_ball = false;
  Eigen::Vector3d ball_pos = Eigen::Vector3d::Zero();  ///< [m]
  Eigen::Vector3d ball_vel = Eigen::Vector3d::Zero();  ///< [m/s]
  bool has_swing = false;          ///< perception has seen a swing start
  double time_since_swing = 0.0;  ///< since the latest swing start perception saw [s]
};

struct TargetPrediction {
  bool valid = false;
  double mean_x = 0.0, mean_z = 0.0;  ///< [m]
  double var_x = 0.0, var_z = 0.0;    ///< [m²]
  int64_t model_version = 0;
};

class TargetPredictor {
 public:
  virtual ~TargetPredictor() = default;
  /// Writes the prediction for `obs`; false (out->valid = false) when there is none.
  virtual bool Predict(const TargetObservation& obs, TargetPrediction* out) = 0;
  virtual int64_t version() const = 0;
  /// Whether a model stands behind the predictions (the robot publishes TT_TARGET_PREDICTION
  /// only then).
  virtual bool has_model() const = 0;
  /// The model's inputs for `obs` written to out[0..n-1] (n <= kMaxTargetInputs of
  /// stroke_features.h), for TT_TARGET_PREDICTION; 0 when it has none. Allocation-free.
  virtual int Inputs(const TargetObservation&, double*) const { return 0; }
};

/// No model: never a prediction.
class NoTargetPredictor final : public TargetPredictor {
 public:
  bool Predict(const TargetObservation&, TargetPrediction* out) override {
    *out = TargetPrediction{};
    return false;
  }
  int64_t version() const override { return 0; }
  bool has_model() const override { return false; }
};

}  // namespace ttbot::prediction
