#include "planning/strike_planner.h"

#include <algorithm>
#include <stdexcept>

namespace ttbot::planning {

using decision::PreparationPose;
using prediction::BallSample;
using prediction::StrikingPoint;

void StrikeConfig::Check() const {
  regions.Check();
  prediction.Check();
  hitting.Check();
  if (sequencer.freeze_before_hit_s >= sequencer.hit_duration_s)
    throw std::invalid_argument("sequencer.freeze_before_hit_s must be below sequencer.hit_duration_s");
}

namespace {

// A ready arm without a hit target goes back to awaiting this long after the last striking
// point it was given (the ball went by, or was never strikable) [s].
constexpr double kReadyTimeout = 0.15;
// A ready arm whose move was made before its ball was perceived waits at most this long after the
// move's start for it: the swing starts ~0.5 s before the opponent's contact and the ball needs
// up to ~1.7 s from there to the hitting plane (the data sets' slowest) [s].
constexpr double kAwaitBallAfterMove = 2.0;

}  // namespace

StrikePlanner::StrikePlanner(const StrikeConfig& config, const models::WamConfig& wam, const models::TableConfig& table,
                             const models::RacketGeometry& racket, std::unique_ptr<decision::PreparationPolicy> policy,
                             std::unique_ptr<prediction::StrikingPointSelector> selector)
    : config_(config),
      wam_(wam),
      table_(table),
      racket_(racket),
      predictor_(config.prediction),
      prediction_(std::make_unique<prediction::FlightPrediction>()),
      points_(std::make_unique<prediction::StrikingPointSet>()),
      selector_(std::move(selector)),
      hitting_(config.hitting, table, racket),
      ik_(wam, config.ik),
      sequencer_(config.sequencer, wam.awaiting()),
      policy_(std::move(policy)) {
  config_.Check();
  if (!policy_ || !selector_) throw std::invalid_argument("StrikePlanner: a preparation policy and a selector are needed");
  // The follow-through comes to rest inside the limits the plan checks use, plus a little.
  const double m = config_.plan_limits.joint_margin + 0.02;
  sequencer_.SetJointLimits(JointVector(wam.joint_lower.data()).array() + m, JointVector(wam.joint_upper.data()).array() - m);
}

StrikePlanner::~StrikePlanner() = default;

JointVector StrikePlanner::PoseJoints(PreparationPose pose) const {
  if (pose == PreparationPose::kNone) return wam_.awaiting();
  return JointVector(config_.sequencer.preparation_q[static_cast<int>(pose)].data());
}

void StrikePlanner::StartFlight(int track_id, double t) {
  track_id_ = track_id;
  flight_start_t_ = t;
  refused_ = false;
  cancelled_ = false;
  have_incoming_ = false;
  have_seed_ = false;
  last_strike_t_ = -1e9;
}

void StrikePlanner::RecoverFrom(const JointState& rest, double t, double duration) {
  sequencer_.ReturnFrom(rest, t, duration);
  cancelled_ = true;
}

const JointState& StrikePlanner::Desired(double t) {
  if (scheduled_ && !scheduled_started_ && t >= scheduled_t_ && sequencer_.phase() == Phase::kAwaiting) {
    StartPreparation(scheduled_pose_, t);
    scheduled_started_ = true;
  }
  if (sequencer_.phase() == Phase::kReady && !sequencer_.has_hit_target()) {
    double since = std::max(last_strike_t_, flight_start_t_ + config_.sequencer.preparation_duration_s);
    // A move made before its ball was perceived (during the opponent's swing: what anticipation
    // is for) waits for that ball's first striking point, not for the last ball's timeout.
    if (await_ball_ && !(have_incoming_ && last_strike_t_ > prepared_t_))
      since = std::max(since, prepared_t_ + kAwaitBallAfterMove);
    if (t > since + kReadyTimeout) sequencer_.CancelHit(t);
  }
  return sequencer_.Desired(t);
}

void StrikePlanner::StartPreparation(decision::PreparationPose pose, double t) {
  sequencer_.StartPreparation(pose, t);
  prepared_t_ = t;
  await_ball_ = !have_incoming_;  // a move during the opponent's swing, before its ball is seen
}

void StrikePlanner::SchedulePreparation(decision::PreparationPose pose, double t) {
  if (pose == decision::PreparationPose::kNone) throw std::invalid_argument("SchedulePreparation: no pose");
  if (scheduled_) throw std::logic_error("SchedulePreparation: one forced move per planner");
  scheduled_ = true;
  scheduled_pose_ = pose;
  scheduled_t_ = t;
}

void StrikePlanner::Step(decision::DecisionInput* in, double start_t) {
  if (in->flight_id != decision_flight_) {  // a new incoming ball: a new decision
    decision_flight_ = in->flight_id;
    decided_ = false;
  }
  step_taken_ = false;
  if (scheduled_) decided_ = true;  // a forced move stands for every decision
  if (decided_) return;
  step_.input = *in;
  step_.decision = policy_->Decide(*in);
  step_.applied = false;
  step_taken_ = true;
  // The sequencer takes a pose only from the awaiting phase; until the arm is back there the
  // policy is asked again (the move starts late, as it would on the robot).
  if (step_.decision.move && sequencer_.phase() == Phase::kAwaiting) {
    StartPreparation(step_.decision.pose, start_t);
    decided_ = true;
    step_.applied = true;
  }
}

bool StrikePlanner::DecideAt(double now, decision::DecisionInput* in) {
  if (!config_.enabled) return false;
  in->from_racket_frame = true;
  Step(in, now);
  return step_taken_;
}

void StrikePlanner::OnOutcome(const prediction::StrokeOutcomeReport& outcome) {
  policy_->OnOutcome(outcome);
  selector_->OnOutcome(outcome);
}

bool StrikePlanner::OnBallState(const BallSample& state, int track_id, const StrikingPoint* truth_hit) {
  if (track_id != track_id_) StartFlight(track_id, state.t);
  standalone_ = decision::DecisionInput{};
  standalone_.flight_id = track_id;
  standalone_.flight_start_t = flight_start_t_;
  standalone_.has_ball = true;
  standalone_.ball_pos = state.pos;
  standalone_.ball_vel = state.vel;
  return OnBallState(state, track_id, &standalone_, truth_hit);
}

bool StrikePlanner::OnBallState(const BallSample& state, int track_id, decision::DecisionInput* decision,
                                const StrikingPoint* truth_hit) {
  step_taken_ = false;
  if (track_id != track_id_) StartFlight(track_id, state.t);
  if (decision) flight_id_ = decision->flight_id;
  if (!config_.enabled) return false;

  predictor_.Predict(state, prediction_.get());
  prediction::BuildStrikingPointSet(*prediction_, config_.prediction, state.t, points_.get());
  points_->t_reachable = sequencer_.EarliestReachableHit(state.t);
  StrikingPoint h;
  const bool have_h = selector_->Select(*points_, &h);
  selection_learned_ = have_h && selector_->Detail(&selection_);
  if (have_h) last_strike_t_ = h.t;
  if (state.vel.x() < 0.0) have_incoming_ = true;

  // Only a ball coming towards the robot calls for a preparation (not one on its way to the
  // opponent, e.g. a rally's feed or the robot's own return).
  if (decision && state.vel.x() < 0.0) {
    decision->t = state.t;
    decision->from_racket_frame = false;
    decision->has_prediction = have_h;
    if (have_h) decision->predicted_hit = h;
    decision->has_true_hit = truth_hit != nullptr;
    if (truth_hit) decision->true_hit = *truth_hit;
    Step(decision, state.t);
  }
  if (!decided(flight_id_) || cancelled_ || !have_h) return false;
  const Phase phase = sequencer_.phase();
  if (phase != Phase::kPreparing && phase != Phase::kReady && phase != Phase::kHitting) return false;
  if (h.t - state.t <= config_.sequencer.freeze_before_hit_s) return false;
  return Replan(h, state);
}

bool StrikePlanner::Replan(const StrikingPoint& h, const BallSample& state) {
  const double t = state.t;
  plan_ = StrikePlan{};
  plan_.plan_id = ++plan_counter_;
  plan_.flight_id = flight_id_;
  plan_.pose = sequencer_.pose();
  plan_.hit_time = h.t;
  plan_.hit_pos = h.pos;
  plan_.ball_vel_in = h.vel;
  plan_.learned_selector = selection_learned_;
  if (selection_learned_) plan_.selection = selection_;

  // Racket state at the hit (inverted contact and flight models).
  if (hitting_.Compute(h, h.spin, &hitting_state_) != HittingStatus::kOk) {
    plan_.reason = HittingStatusName(hitting_state_.status);
    return true;
  }
  plan_.racket_normal = hitting_state_.normal;
  plan_.racket_vel = hitting_state_.racket_velocity;
  plan_.ball_vel_out = hitting_state_.ball_velocity_out;

  // Joints at the hit: warm start from this ball's last solution, posture pulled to the pose.
  const JointVector rest = PoseJoints(plan_.pose);
  const kinematics::IkResult ik =
      ik_.Solve(hitting_state_.racket_center, hitting_state_.normal, have_seed_ ? ik_seed_ : rest, rest);
  if (ik.status != kinematics::IkStatus::kOk) {
    plan_.reason = kinematics::IkStatusName(ik.status);
    return true;
  }
  plan_.hit_state.q = ik.q;
  plan_.hit_state.qd = ik_.JointVelocity(ik.q, hitting_state_.normal, hitting_state_.racket_velocity);
  plan_.hit_state.qdd.setZero();

  // The hitting movement the sequencer will run, checked before it is handed over.
  Quintic hit_move;
  if (!sequencer_.PlanHittingMovement(plan_.hit_state, h.t, t, &hit_move)) {
    plan_.reason = "too_late";
    return true;
  }
  PlanCheck check = CheckPlan(hit_move, wam_, table_, racket_, config_.plan_limits);
  if (check.safe) {
    // The follow-through the sequencer appends must be safe as well.
    const PlanCheck follow =
        CheckPlan(sequencer_.FollowThrough(plan_.hit_state), wam_, table_, racket_, config_.plan_limits);
    if (!follow.safe) check = follow;
  }
  plan_.feasible = check.feasible;
  plan_.safe = check.safe;
  if (!check.safe) {
    // Refused: never executed, and this ball gets no further plans (a hitting movement under way
    // is cancelled: the arm returns to the awaiting pose). Except for a preparation made before
    // the ball was seen (during the opponent's swing), before its hitting movement: it plans from
    // the ball's first, still uncertain states, where a plan may be unsafe and a later one not;
    // there only the target is dropped.
    plan_.reason = PlanIssueName(check.reason);
    refused_ = true;
    if (await_ball_ && sequencer_.phase() != Phase::kHitting) {
      sequencer_.ClearHitTarget();  // if no safe plan comes, the ready timeout returns the arm
    } else {
      cancelled_ = true;
      if (sequencer_.phase() == Phase::kPreparing)
        sequencer_.ClearHitTarget();  // the preparation completes; then the ready timeout returns
      else
        sequencer_.CancelHit(t);
    }
    return true;
  }
  if (!check.feasible) plan_.reason = PlanIssueName(check.reason);
  sequencer_.SetHitTarget(plan_.hit_state, h.t, t);
  plan_.used = true;
  ik_seed_ = ik.q;
  have_seed_ = true;
  return true;
}

}  // namespace ttbot::planning
