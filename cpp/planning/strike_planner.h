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
// table) is refused: the hit is cancelled, the arm returns to the awaiting pose (the safe state)
// and this incoming ball gets no further plans; but a preparation made before its ball was seen
// only drops the target until its hitting movement starts (a later, safe plan may still be used). An infeasible plan (too fast) is still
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
#include "prediction/striking_database.h"
#include "prediction/striking_points.h"

namespace ttbot::planning {

/// The preparation policies the config can name. kLearned is the reaction policy of a model file
/// (policy_model; decision/lspi_policy.h); a learned policy pushed while running replaces any kind.
enum class PolicyKind { kFixed, kOracle, kLearned };
inline const auto& EnumNames(PolicyKind) {
  static constexpr std::array<common::EnumName<PolicyKind>, 3> k = {
      {{PolicyKind::kFixed, "fixed"}, {PolicyKind::kOracle, "oracle"}, {PolicyKind::kLearned, "learned"}}};
  return k;
}

/// The striking-point selectors the config can name: the anticipation paper's virtual hitting
/// plane, or the striking-point paper's learned selector (prediction/learned_striking_selector.h;
/// it starts with an empty database: every estimate 1, drawn with variance gamma).
enum class SelectorKind { kVirtualPlane, kLearned };
inline const auto& EnumNames(SelectorKind) {
  static constexpr std::array<common::EnumName<SelectorKind>, 2> k = {
      {{SelectorKind::kVirtualPlane, "virtual_plane"}, {SelectorKind::kLearned, "learned"}}};
  return k;
}

struct StrikeConfig {
  bool enabled = true;             ///< false: the arm holds the awaiting pose
  /// fixed: always `pose`; oracle: the region of the true hit; learned: the model of policy_model
  PolicyKind policy = PolicyKind::kFixed;
  std::string policy_model;        ///< the learned policy's model file, a policy_model_t's LCM encoding (rt/ loads it)
  decision::PreparationPose pose = decision::PreparationPose::kForehand;  ///< of the fixed policy (the default launcher serves to the forehand)
  double react_after_s = 0.05;     ///< the move to the preparation pose starts this long after a flight starts [s]
  decision::RegionConfig regions;
  SelectorKind selector = SelectorKind::kVirtualPlane;
  prediction::StrikingSelectorConfig striking;  ///< of the learned selector
  /// The learned selector's database at start, a striking_model_t's LCM encoding (rt/ loads it;
  /// "": empty, with `striking`'s parameters).
  std::string striking_model;
  SequencerConfig sequencer;
  prediction::PredictionConfig prediction;
  HittingStateConfig hitting;
  kinematics::RacketIkConfig ik;
  PlanLimitsConfig plan_limits;

  void Check() const;

  template <class A> void Serialize(A* a) {
    using common::Limits;
    a->Visit("enabled", &enabled, "plan and execute strokes (false: hold the awaiting pose)");
    a->Visit("policy", &policy, "preparation-pose decision: fixed pose, oracle, or learned (from policy_model)");
    a->Visit("policy_model", &policy_model,
             "learned policy's model file, a policy_model_t's LCM encoding (only with policy: learned)");
    a->Visit("pose", &pose, "pose of the fixed policy: forehand, middle or backhand");
    a->Visit("react_after_s", &react_after_s, "start of the move to the preparation pose after the flight starts [s]",
             Limits::Range(0.0, 5.0));
    a->Visit("regions", &regions, "regions of the hitting plane and their poses");
    a->Visit("selector", &selector, "striking-point selector: virtual_plane, or learned (the striking-point paper)");
    a->Visit("striking", &striking, "the learned striking-point selector's database: U_N, Sigma_h, gamma");
    a->Visit("striking_model", &striking_model,
             "the learned selector's database at start, a striking_model_t's LCM encoding (\"\": empty; only with selector: learned)");
    a->Visit("sequencer", &sequencer, "movement phases and preparation poses");
    a->Visit("prediction", &prediction, "flight prediction and striking points");
    a->Visit("hitting", &hitting, "racket hitting state: landing target and models");
    a->Visit("ik", &ik, "racket inverse kinematics");
    a->Visit("plan_limits", &plan_limits, "feasibility and safety checks of plans");
  }
};

/// One decision step: the policy's input and answer (the content of decision_t).
struct DecisionStep {
  decision::DecisionInput input;
  decision::Decision decision;
  bool applied = false;  ///< a move the sequencer took (else: wait, or the arm was not awaiting yet)
};

/// One replan: what was decided and why (the content of strike_plan_t).
struct StrikePlan {
  int plan_id = 0;
  int flight_id = 0;  ///< the robot's flight id of the incoming ball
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
  bool learned_selector = false;         ///< h was drawn by a learned selector (selection below)
  prediction::SelectionDetail selection;  ///< its estimate and draw
};

class StrikePlanner {
 public:
  /// `policy` chooses the preparation pose, `selector` the striking point (both injected; see
  /// planning/configured_parts.h for the ones the config names). Throws std::invalid_argument on
  /// a bad config or a missing part.
  StrikePlanner(const StrikeConfig& config, const models::WamConfig& wam, const models::TableConfig& table,
                const models::RacketGeometry& racket, std::unique_ptr<decision::PreparationPolicy> policy,
                std::unique_ptr<prediction::StrikingPointSelector> selector);
  ~StrikePlanner();

  /// A new ball state estimate (position, velocity, spin if known) at time t = state.t, of the
  /// perceived track `track_id` (perception's count of flights: the planner's per-flight state
  /// restarts with it). `decision` (not null) is the robot's context for the decision step this
  /// ball state makes while the ball comes towards the robot: its flight_id is the robot's flight
  /// id, which the plans carry; the planner fills in the time, the predicted striking point and
  /// `truth_hit` (the simulator's true crossing, for the oracle policy only). Returns true when a
  /// plan was made (see plan()); decision_taken() tells whether the policy was asked.
  bool OnBallState(const prediction::BallSample& state, int track_id, decision::DecisionInput* decision,
                   const prediction::StrikingPoint* truth_hit);
  /// The same without a robot around the planner (tools, tests): the perceived track is the
  /// incoming ball, decided for from its ball states alone (flight id = track id).
  bool OnBallState(const prediction::BallSample& state, int track_id, const prediction::StrikingPoint* truth_hit);
  /// A decision step at a racket frame (the opponent's swing, before the ball comes): asks the
  /// policy unless it already moved for in->flight_id; a move starts at `now`. Returns whether the
  /// policy was asked (then last_decision() holds the step).
  bool DecideAt(double now, decision::DecisionInput* in);
  /// The outcome hook: forwarded to the policy and the selector.
  void OnOutcome(const prediction::StrokeOutcomeReport& outcome);
  /// An experiment's reaction, forced (the anticipation paper's outcomes of every preparation pose
  /// and reaction time, Sec. IV; rt/outcome_episode.h): the move to `pose` starts at the first
  /// control tick at or after t (Desired), and the policy is not asked: every incoming ball counts
  /// as decided. Once per planner.
  void SchedulePreparation(decision::PreparationPose pose, double t);

  /// After a safety fault (robot/robot.h: Reset): back to the awaiting pose from `rest`; the flight
  /// being played gets no further plan.
  void RecoverFrom(const JointState& rest, double t, double duration);

  /// The desired joint state at time t (control rate; advance t monotonically).
  /// A ready arm that got no hitting state goes back to the awaiting pose shortly after the
  /// last striking point it was given.
  const JointState& Desired(double t);

  const StrikePlan& plan() const { return plan_; }
  Phase phase() const { return sequencer_.phase(); }
  bool needs_truth() const { return config_.policy == PolicyKind::kOracle; }
  /// The policy is still to choose a pose for the current incoming ball.
  bool deciding() const { return !decided_; }
  /// The policy already moved for the robot's flight `flight_id`.
  bool decided(int flight_id) const { return flight_id == decision_flight_ && decided_; }
  /// The last decision step (valid after OnBallState/DecideAt reported one).
  const DecisionStep& last_decision() const { return step_; }
  bool decision_taken() const { return step_taken_; }
  const decision::PreparationPolicy& policy() const { return *policy_; }
  /// The policy's owner, for a learned policy's swap between ticks (robot::ModelUpdates): an
  /// exchange of pointers. The per-flight decision state stays the planner's, so a swap within a
  /// decision window hands the rest of that window to the new policy.
  std::unique_ptr<decision::PreparationPolicy>* policy_slot() { return &policy_; }
  /// The selector's owner, for a pushed striking database's swap between ticks (the same way).
  std::unique_ptr<prediction::StrikingPointSelector>* selector_slot() { return &selector_; }
  const prediction::StrikingPointSelector& selector() const { return *selector_; }
  /// True once an unsafe plan was refused for the current flight.
  bool refused() const { return refused_; }
  const prediction::FlightPrediction& prediction() const { return *prediction_; }
  const prediction::StrikingPointSet& striking_points() const { return *points_; }
  const StrokeSequencer& sequencer() const { return sequencer_; }
  const StrikeConfig& config() const { return config_; }
  /// The preparation pose's joints [rad].
  JointVector PoseJoints(decision::PreparationPose pose) const;

 private:
  void StartFlight(int track_id, double t);
  // The move to a preparation pose (a decision's or a forced one), with what the ready timeout needs.
  void StartPreparation(decision::PreparationPose pose, double t);
  // Asks the policy (input complete); `start_t`: when a move starts.
  void Step(decision::DecisionInput* in, double start_t);
  bool Replan(const prediction::StrikingPoint& h, const prediction::BallSample& state);

  StrikeConfig config_;
  models::WamConfig wam_;
  models::TableConfig table_;
  models::RacketGeometry racket_;
  prediction::FlightPredictor predictor_;
  std::unique_ptr<prediction::FlightPrediction> prediction_;  // large: on the heap, made once
  std::unique_ptr<prediction::StrikingPointSet> points_;
  prediction::SelectionDetail selection_;  // the selector's detail of the last Select
  bool selection_learned_ = false;
  std::unique_ptr<prediction::StrikingPointSelector> selector_;
  RacketHittingState hitting_;
  kinematics::RacketIk ik_;
  StrokeSequencer sequencer_;
  std::unique_ptr<decision::PreparationPolicy> policy_;

  int track_id_ = -1;            // perceived track of the ball the planner follows
  int flight_id_ = 0;            // the robot's flight id the plans carry
  double flight_start_t_ = 0.0;  // first state of the track [s]
  int decision_flight_ = -1;     // the robot's flight id the decision below is for
  bool decided_ = false;
  double prepared_t_ = -1e9;     // when the last move to a preparation pose started [s]
  bool await_ball_ = false;      // that move came before its ball was seen coming
  bool have_incoming_ = false;   // the current track has come towards the robot
  bool scheduled_ = false;       // SchedulePreparation: a forced move
  bool scheduled_started_ = false;
  decision::PreparationPose scheduled_pose_ = decision::PreparationPose::kNone;
  double scheduled_t_ = 0.0;
  DecisionStep step_;
  bool step_taken_ = false;
  decision::DecisionInput standalone_;  // the context of the robot-less OnBallState
  bool refused_ = false;    // an unsafe plan was refused for the current flight
  bool cancelled_ = false;  // ... while its hitting movement ran: no further plans
  bool have_seed_ = false;
  JointVector ik_seed_ = JointVector::Zero();
  double last_strike_t_ = -1e9;  // hit time of the last selected striking point [s]
  int plan_counter_ = 0;
  StrikePlan plan_;
  HittingState hitting_state_;
};

}  // namespace ttbot::planning
