#pragma once
// Which preparation pose to move to, and when: the decision interface of the anticipation
// paper's MDP (Wang et al. 2011, Sec. IV; ALGORITHMS.md part A). At every decision step the
// policy either waits (action 0) or chooses one of the three poses; once a pose is chosen the move
// cannot be undone, so the policy is not asked again for this incoming ball.
//
// Decision steps: every racket frame (60 Hz) from the start of the opponent's swing, and every
// ball state (200 Hz) once the incoming ball is perceived, until the policy moves or the incoming
// ball is gone (robot/robot.h). The input holds what the paper's state is made of: the perceived
// racket track, the ball state, the robot's state, the time since the swing started and the target
// prediction (mean and variance of X and Z on the hitting plane, prediction/target_predictor.h).
//
// Implementations here: FixedPosePolicy ("always pose X", at a given reaction time after the
// incoming ball is first perceived) and OraclePolicy (the pose whose region contains the *true*
// hitting point, at a given reaction time; for evaluation only, it reads the simulator's truth).
// The learned reaction policies implement the same interface; they arrive as models.

#include <cstdint>
#include <limits>

#include "decision/preparation_pose.h"
#include "models/wam_dh_table.h"
#include "prediction/ball_trajectory.h"
#include "prediction/stroke_outcome.h"
#include "prediction/target_predictor.h"

namespace ttbot::decision {

struct DecisionInput {
  double t = 0.0;                  ///< time of the observation this step decides on [s]
  int flight_id = 0;               ///< the robot's flight id of the incoming ball
  /// When the incoming ball was first perceived coming towards the robot [s]; +∞ while it was not.
  double flight_start_t = std::numeric_limits<double>::infinity();
  bool from_racket_frame = false;  ///< this step is a racket frame's (else a ball state's)
  // The opponent's racket as perceived (its latest estimate).
  bool has_racket = false;
  Eigen::Vector3d racket_center = Eigen::Vector3d::Zero();
  Eigen::Vector3d racket_normal = -Eigen::Vector3d::UnitX();
  Eigen::Vector3d racket_velocity = Eigen::Vector3d::Zero();
  double racket_confidence = 0.0;
  // The ball state (the filter's, at t).
  bool has_ball = false;
  Eigen::Vector3d ball_pos = Eigen::Vector3d::Zero();
  Eigen::Vector3d ball_vel = Eigen::Vector3d::Zero();
  // The robot.
  models::JointVector q = models::JointVector::Zero();
  models::JointVector qd = models::JointVector::Zero();
  int phase = 0;  ///< planning::Phase
  // The opponent's swing as perception saw it start.
  bool has_swing = false;
  double time_since_swing = 0.0;  ///< [s]
  prediction::TargetPrediction target;  ///< target.valid = false: no prediction
  // The predicted striking point (from the ball's flight), once the ball is incoming.
  bool has_prediction = false;
  prediction::StrikingPoint predicted_hit;
  bool has_true_hit = false;  ///< simulator truth, for the oracle only
  prediction::StrikingPoint true_hit;
};

struct Decision {
  bool move = false;  ///< false: wait (action 0)
  PreparationPose pose = PreparationPose::kNone;
  bool explore = false;  ///< an exploration step (ε-greedy), not the greedy action
};

class PreparationPolicy {
 public:
  virtual ~PreparationPolicy() = default;
  /// Called at each decision step until it returns move = true for this flight.
  virtual Decision Decide(const DecisionInput& in) = 0;
  /// The model version behind the decisions (0: a policy without a model).
  virtual int64_t version() const { return 0; }
  /// The outcome hook: how the stroke of an incoming ball it decided for ended.
  virtual void OnOutcome(const prediction::StrokeOutcomeReport&) {}
};

/// Always `pose`, moving `react_after_s` after the incoming ball was first perceived.
class FixedPosePolicy final : public PreparationPolicy {
 public:
  FixedPosePolicy(PreparationPose pose, double react_after_s) : pose_(pose), react_after_s_(react_after_s) {}
  Decision Decide(const DecisionInput& in) override {
    if (!(in.t - in.flight_start_t >= react_after_s_)) return {};
    return {true, pose_};
  }

 private:
  PreparationPose pose_;
  double react_after_s_;
};

/// The pose of the region that holds the true hitting point, `react_after_s` after the incoming
/// ball was first perceived. Waits while the truth is unknown.
class OraclePolicy final : public PreparationPolicy {
 public:
  OraclePolicy(const RegionConfig& regions, double react_after_s) : regions_(regions), react_after_s_(react_after_s) {}
  Decision Decide(const DecisionInput& in) override {
    if (!in.has_true_hit || !(in.t - in.flight_start_t >= react_after_s_)) return {};
    return {true, regions_.RegionOf(in.true_hit.pos.y())};
  }

 private:
  RegionConfig regions_;
  double react_after_s_;
};

}  // namespace ttbot::decision
