#pragma once
// The striking pipeline of one robot, run at every new ball state (200 Hz) and every control
// tick (500 Hz):
//
//   ball state ─▶ FlightPredictor ─▶ H (striking points, eq. 1) ─▶ selector ─▶ h = (p, v, t)
//        │                                                                      │
//        └─▶ PreparationPolicy (which pose, when; once per incoming ball)        ▼
//                  │                                   RacketHittingState (n, v_r for the target)
//                  ▼                                                            ▼
//            StrokeSequencer ◀── SetHitTarget ◀── CheckPlan ◀── quintic ◀── RacketIk (q, q̇)
//                  │
//                  ▼
//            Desired(t) ─▶ inverse-dynamics controller (the caller)
//
// Replanning: every ball state until freeze_before_hit_s before the hit; each replan is one
// StrikePlan (published on TT_STRIKE_PLAN by the caller). A plan whose IK or hitting state
// fails is reported and not used (the previous target stays). An unsafe plan (joint limits,
// table) is refused: the hit is cancelled, the arm returns to the awaiting pose (the safe
// state) and this incoming ball gets no further plans. An infeasible plan (too fast) is still
// executed: the torque limits decide in physics.
//
// Allocation-free after construction; single-threaded (the realtime loop).

#include <array>
#include <memory>
#include <string>

#include "common/enum_names.h"
#include "common/serialize.h"
#include "decision/preparation_policy.h"
#include "kinematics/racket_ik.h"
#include "models/racket_geometry.h"
#include "models/table.h"
#include "models/wam_config.h"
#include "planning/plan_checks.h"
#include "planning/racket_hitting_state.h"
#include "planning/stroke_sequencer.h"
#include "prediction/flight_predictor.h"
#include "prediction/striking_points.h"

namespace ttbot::planning {

/// The preparation policies the config can name (the learned ones arrive as models).
enum class PolicyKind { kFixed, kOracle };
inline const auto& EnumNames(PolicyKind) {
  static constexpr std::array<common::EnumName<PolicyKind>, 2> k = {{{PolicyKind::kFixed, "fixed"}, {PolicyKind::kOracle, "oracle"}}};
  return k;
}

struct StrikeConfig {
  bool enabled = true;             ///< false: the arm holds the awaiting pose
  PolicyKind policy = PolicyKind::kFixed;  ///< fixed: always `pose`; oracle: the region of the true hit
  decision::PreparationPose pose = decision::PreparationPose::kForehand;  ///< of the fixed policy (the default launcher serves to the forehand)
  double react_after_s = 0.05;     ///< the move to the preparation pose starts this long after a flight starts [s]
  decision::RegionConfig regions;
  SequencerConfig sequencer;
  prediction::PredictionConfig prediction;
  HittingStateConfig hitting;
  kinematics::RacketIkConfig ik;
  PlanLimitsConfig plan_limits;

  void Check() const;

  template <class A> void Serialize(A* a) {
    using common::Limits;
    a->Visit("enabled", &enabled, "plan and execute strokes (false: hold the awaiting pose)");
    a->Visit("policy", &policy, "preparation-pose decision: fixed pose or oracle");
    a->Visit("pose", &pose, "pose of the fixed policy: forehand, middle or backhand");
    a->Visit("react_after_s", &react_after_s, "start of the move to the preparation pose after the flight starts [s]",
             Limits::Range(0.0, 5.0));
    a->Visit("regions", &regions, "regions of the hitting plane and their poses");
    a->Visit("sequencer", &sequencer, "movement phases and preparation poses");
    a->Visit("prediction", &prediction, "flight prediction and striking points");
    a->Visit("hitting", &hitting, "racket hitting state: landing target and models");
    a->Visit("ik", &ik, "racket inverse kinematics");
    a->Visit("plan_limits", &plan_limits, "feasibility and safety checks of plans");
  }
};

/// One replan: what was decided and why (the content of strike_plan_t).
struct StrikePlan {
  int plan_id = 0;
  int flight_id = 0;
  decision::PreparationPose pose = decision::PreparationPose::kNone;
  double hit_time = 0.0;                                          ///< [s]
  Eigen::Vector3d hit_pos = Eigen::Vector3d::Zero();              ///< striking point p [m]
  Eigen::Vector3d ball_vel_in = Eigen::Vector3d::Zero();          ///< [m/s]
  Eigen::Vector3d ball_vel_out = Eigen::Vector3d::Zero();         ///< required after the hit [m/s]
  Eigen::Vector3d racket_normal = Eigen::Vector3d::UnitX();
  Eigen::Vector3d racket_vel = Eigen::Vector3d::Zero();           ///< [m/s]
  JointState hit_state;                                           ///< q, q̇ at the hit
  bool used = false;      ///< handed to the sequencer
  bool feasible = false;  ///< within velocity/acceleration limits
  bool safe = false;      ///< within joint limits and clear of the table
  /// Static string: "" when used and feasible, else what failed (hitting/IK status, plan issue).
  const char* reason = "";
};

class StrikePlanner {
 public:
  /// Throws std::invalid_argument on a bad config.
  StrikePlanner(const StrikeConfig& config, const models::WamConfig& wam, const models::TableConfig& table,
                const models::RacketGeometry& racket);
  ~StrikePlanner();

  /// A new ball state estimate (position, velocity, spin if known) of flight `flight_id` at
  /// time t = state.t. `truth_hit`, when not null, is the simulator's true hitting-plane
  /// crossing (for the oracle policy only). Returns true when a plan was made (see plan()).
  bool OnBallState(const prediction::BallSample& state, int flight_id, const prediction::StrikingPoint* truth_hit);

  /// The desired joint state at time t (control rate; advance t monotonically).
  /// A ready arm that got no hitting state goes back to the awaiting pose shortly after the
  /// last striking point it was given.
  const JointState& Desired(double t);

  const StrikePlan& plan() const { return plan_; }
  Phase phase() const { return sequencer_.phase(); }
  bool needs_truth() const { return config_.policy == PolicyKind::kOracle; }
  /// The policy is still to choose a pose for the current flight.
  bool deciding() const { return !decided_; }
  /// True once an unsafe plan was refused for the current flight.
  bool refused() const { return refused_; }
  const prediction::FlightPrediction& prediction() const { return *prediction_; }
  const prediction::StrikingPointSet& striking_points() const { return *points_; }
  const StrokeSequencer& sequencer() const { return sequencer_; }
  const StrikeConfig& config() const { return config_; }
  /// The preparation pose's joints [rad].
  JointVector PoseJoints(decision::PreparationPose pose) const;

 private:
  void StartFlight(int flight_id, double t);
  bool Replan(const prediction::StrikingPoint& h, const prediction::BallSample& state);

  StrikeConfig config_;
  models::WamConfig wam_;
  models::TableConfig table_;
  models::RacketGeometry racket_;
  prediction::FlightPredictor predictor_;
  std::unique_ptr<prediction::FlightPrediction> prediction_;  // large: on the heap, made once
  std::unique_ptr<prediction::StrikingPointSet> points_;
  prediction::VirtualPlaneSelector selector_;
  RacketHittingState hitting_;
  kinematics::RacketIk ik_;
  StrokeSequencer sequencer_;
  std::unique_ptr<decision::PreparationPolicy> policy_;

  int flight_id_ = -1;
  double flight_start_t_ = 0.0;
  bool decided_ = false;
  bool refused_ = false;
  bool have_seed_ = false;
  JointVector ik_seed_ = JointVector::Zero();
  double last_strike_t_ = -1e9;  // hit time of the last selected striking point [s]
  int plan_counter_ = 0;
  StrikePlan plan_;
  HittingState hitting_state_;
};

}  // namespace ttbot::planning
