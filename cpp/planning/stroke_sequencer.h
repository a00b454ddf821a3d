#pragma once
// The movement phases of a stroke (anticipation paper, Wang et al. 2011, Fig. 1):
//
//   awaiting ──StartPreparation(pose)──▶ preparing ──▶ ready ──(t ≥ t_hit − T_hit)──▶ hitting
//      ▲                                  (quintic, completes                 (quintic to the hitting
//      │                                   once started)                      state at t_hit, replanned
//      └── returning ◀── follow-through ◀─────────────────────────────────────  until t_hit − T_freeze)
//
// Every move is a fifth-order polynomial in joint space (planning/quintic.h) from the current
// *desired* state, so the reference is continuous in q, q̇, q̈ across phase changes. The move to
// a preparation pose always completes: the hitting movement starts at the later of
// t_hit − hit_duration and the end of the preparation, so a late decision leaves less time for
// the hit and demands more acceleration than the motors can give. That is the limitation the
// anticipation paper is about, and it is kept on purpose: an infeasible hitting movement is
// still executed and the torque limits decide in physics.
//
// Not realtime-critical decisions live elsewhere: which pose and when (decision/), where and
// how to hit (the strike planner). This class only sequences, allocation-free.

#include <array>

#include "common/serialize.h"
#include "decision/preparation_pose.h"
#include "planning/quintic.h"

namespace ttbot::planning {

enum class Phase : int8_t {  // values match ttbot_msgs::robot_state_t::PHASE_*
  kAwaiting = 0, kPreparing = 1, kHitting = 2, kFollowThrough = 3, kReturning = 4, kSafeStop = 5, kReady = 6
};
const char* PhaseName(Phase p);

struct SequencerConfig {
  /// Joint angles of the forehand, middle and backhand preparation poses [rad]: blade centre
  /// at (−1.75, −0.45 / 0 / +0.45, 1.0), 0.15 m behind the virtual hitting plane, normal +x;
  /// among IK solutions from random seeds, the one that balances joint-limit margin (≥ 0.49
  /// rad), joint speed for a 3 m/s stroke from there and distance to the awaiting pose.
  /// Derivation: README, "Preparation poses".
  std::array<std::array<double, 7>, 3> preparation_q = {{
      {0.8586, 0.0387, -0.0326, 1.6827, -2.3775, -0.8562, 0.4793},
      {1.6360, -1.0434, -0.8579, 2.2282, -2.3286, -0.5816, 0.1079},
      {1.4687, -1.5090, -1.0739, 1.7282, -2.0016, -1.1071, 0.1627}}};
  double preparation_duration_s = 0.4;  ///< awaiting -> preparation pose
  double hit_duration_s = 0.4;          ///< planned length of the hitting movement
  double freeze_before_hit_s = 0.03;    ///< no replanning closer to the hit than this
  double follow_through_s = 0.25;       ///< decelerate to rest after the hit
  double return_duration_s = 0.5;       ///< back to the awaiting pose (in time for the next ball of a rally)
  /// The shortest hitting movement worth planning: a striking point sooner than this after the
  /// hitting movement could start is out of the arm's reach in time (EarliestReachableHit; the
  /// learned striking-point selector does not choose it). 0.15 s: from the forehand preparation
  /// pose, a quintic of 0.15 s reaches 94 % of the forehand serves' striking states within the
  /// WAM's joint velocity and acceleration limits (plan_checks.h; README, "Where to strike").
  double min_hit_duration_s = 0.15;

  template <class A> void Serialize(A* a) {
    using common::Limits;
    a->Visit("preparation_q", &preparation_q, "forehand, middle, backhand preparation poses [rad]", Limits::Range(-7, 7));
    a->Visit("preparation_duration_s", &preparation_duration_s, "move from the awaiting to a preparation pose [s]",
             Limits::Range(0.05, 3));
    a->Visit("hit_duration_s", &hit_duration_s, "planned length of the hitting movement [s]", Limits::Range(0.05, 2));
    a->Visit("freeze_before_hit_s", &freeze_before_hit_s, "last replanning this long before the hit [s]",
             Limits::Range(0, 0.5));
    a->Visit("follow_through_s", &follow_through_s, "follow-through to rest after the hit [s]", Limits::Range(0.05, 2));
    a->Visit("return_duration_s", &return_duration_s, "return to the awaiting pose [s]", Limits::Range(0.1, 5));
    a->Visit("min_hit_duration_s", &min_hit_duration_s,
             "shortest hitting movement: sooner striking points are out of reach in time [s]", Limits::Range(0, 2));
  }
};

class StrokeSequencer {
 public:
  StrokeSequencer(const SequencerConfig& config, const JointVector& awaiting_q);

  /// Starts the (irreversible) move to a preparation pose; ignored unless awaiting.
  void StartPreparation(decision::PreparationPose pose, double t);
  /// Sets or updates the hitting state wanted at t_hit. Before the hitting movement has
  /// started it only records the target; during it, replans from the current desired state
  /// unless within freeze_before_hit_s of the hit. Ignored in other phases.
  void SetHitTarget(const JointState& hit, double t_hit, double t);
  /// Cancels a pending or running hit: follow-through is skipped, the arm returns to awaiting.
  void CancelHit(double t);
  /// The hitting movement to `hit` at t_hit as it would run if the target were set at time t:
  /// from the reference at t when hitting already, else from the preparation pose at rest,
  /// starting at the latest of t, the end of the preparation and t_hit − hit_duration_s. False
  /// (and *out untouched) when no phase with a hit is running or less than 1 ms would be left.
  bool PlanHittingMovement(const JointState& hit, double t_hit, double t, Quintic* out) const;
  /// The earliest striking time the arm can reach from the movement running at t, before the
  /// hitting movement has begun: the preparation's end (preparing) or t (ready), plus
  /// min_hit_duration_s. −∞ in the other phases: once hitting, the movement is replanned from
  /// where it is; before a preparation, the pose and its timing are not known yet.
  double EarliestReachableHit(double t) const;
  /// Forgets a pending hit target without changing the movement.
  void ClearHitTarget() { has_target_ = false; }
  /// Stops where the reference is (zero velocity over follow_through_s) and stays there.
  void SafeStop(double t);
  /// After a safety fault: forgets any hit and moves from `from` (where the arm came to rest) back
  /// to the awaiting pose in `duration`.
  void ReturnFrom(const JointState& from, double t, double duration);

  /// Joint range the follow-through must stay in (default: unbounded) [rad].
  void SetJointLimits(const JointVector& lower, const JointVector& upper);
  /// The follow-through after hitting with `hit`: a quintic to rest at q + ½ T q̇ (the hitting
  /// velocity's direction kept), T = follow_through_s, shortened (not below a tenth of it) so
  /// that no joint's ½ T |q̇_j| passes its limit (SetJointLimits).
  Quintic FollowThrough(const JointState& hit) const;

  /// The desired joint state at time t (advance t monotonically); runs phase transitions.
  const JointState& Desired(double t);

  Phase phase() const { return phase_; }
  decision::PreparationPose pose() const { return pose_; }
  bool has_hit_target() const { return has_target_; }
  double hit_time() const { return t_hit_; }
  /// The hitting movement currently planned (valid in kHitting).
  const Quintic& hitting_movement() const { return move_; }
  double hitting_start_time() const { return move_t0_; }

 private:
  void StartMove(const JointState& to, double duration, double t, Phase phase);

  SequencerConfig config_;
  JointState awaiting_;
  Phase phase_ = Phase::kAwaiting;
  decision::PreparationPose pose_ = decision::PreparationPose::kNone;
  Quintic move_;
  double move_t0_ = 0.0;
  JointState desired_;
  bool has_target_ = false;
  JointState target_;
  double t_hit_ = 0.0;
  JointVector lower_ = JointVector::Constant(-1e9);
  JointVector upper_ = JointVector::Constant(1e9);
};

}  // namespace ttbot::planning
