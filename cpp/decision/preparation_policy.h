#pragma once
// Which preparation pose to move to, and when: the decision interface of the anticipation
// paper's MDP (Wang et al. 2011, Sec. IV). At every decision step the policy either waits
// (action 0) or chooses one of the three poses; once a pose is chosen the move cannot be
// undone, so the policy is not asked again for this incoming ball.
//
// Implementations here: FixedPosePolicy ("always pose X", at a given reaction time) and
// OraclePolicy (the pose whose region contains the *true* hitting point, at a given reaction
// time; for evaluation only, it reads the simulator's truth). The learned reaction policy of
// the anticipation issue implements the same interface.

#include "decision/preparation_pose.h"
#include "prediction/ball_trajectory.h"

namespace ttbot::decision {

struct DecisionInput {
  double t = 0.0;                  ///< now [s]
  double flight_start_t = 0.0;     ///< when the incoming ball left the opponent / launcher [s]
  int flight_id = 0;
  bool has_prediction = false;     ///< the predicted hitting point below is valid
  prediction::StrikingPoint predicted_hit;
  bool has_true_hit = false;       ///< simulator truth, for the oracle only
  prediction::StrikingPoint true_hit;
};

struct Decision {
  bool move = false;  ///< false: wait (action 0)
  PreparationPose pose = PreparationPose::kNone;
};

class PreparationPolicy {
 public:
  virtual ~PreparationPolicy() = default;
  /// Called at each decision step until it returns move = true for this flight.
  virtual Decision Decide(const DecisionInput& in) = 0;
};

/// Always `pose`, moving `react_after_s` after the flight starts.
class FixedPosePolicy final : public PreparationPolicy {
 public:
  FixedPosePolicy(PreparationPose pose, double react_after_s) : pose_(pose), react_after_s_(react_after_s) {}
  Decision Decide(const DecisionInput& in) override {
    if (in.t - in.flight_start_t < react_after_s_) return {};
    return {true, pose_};
  }

 private:
  PreparationPose pose_;
  double react_after_s_;
};

/// The pose of the region that holds the true hitting point, `react_after_s` after the flight
/// starts. Waits while the truth is unknown.
class OraclePolicy final : public PreparationPolicy {
 public:
  OraclePolicy(const RegionConfig& regions, double react_after_s) : regions_(regions), react_after_s_(react_after_s) {}
  Decision Decide(const DecisionInput& in) override {
    if (!in.has_true_hit || in.t - in.flight_start_t < react_after_s_) return {};
    return {true, regions_.RegionOf(in.true_hit.pos.y())};
  }

 private:
  RegionConfig regions_;
  double react_after_s_;
};

}  // namespace ttbot::decision
