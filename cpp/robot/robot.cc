#include "robot/robot.h"

#include <cmath>
#include <stdexcept>

#include "kinematics/wam_dh.h"
#include "prediction/stroke_features.h"
#include "decision/decision_state.h"
#include "models/wam_mjcf.h"
#include "wire/channels.h"
#include "wire/robot_messages.h"

namespace ttbot::robot {
Robot::Robot(const RobotConfig& config, const RobotPorts& ports, RobotParts parts, wire::Publisher* publisher)
    : config_(config),
      ports_(ports),
      publisher_(publisher),
      target_predictor_(parts.target_predictor ? std::move(parts.target_predictor)
                                               : std::make_unique<prediction::NoTargetPredictor>()),
      // A ball 0.3 m beyond the hitting plane is past the robot.
      incoming_(config.swing, config.strike.prediction.hitting_plane_x - 0.3, IncomingBall::kMinSpeed, IncomingBall::kMaxGapS,
                config.strike.prediction.table.height + config.strike.prediction.ball.radius,
                config.strike.prediction.ball.gravity),
      own_reward_(config.reward, config.strike.prediction.ball.gravity) {
  if (!ports_.clock || !ports_.arm || !publisher_) throw std::invalid_argument("Robot: a clock, an arm and a wire are needed");
  if (!ports_.ball_cameras == !ports_.ball_state)
    throw std::invalid_argument("Robot: exactly one of ball cameras and an external ball state is needed");
  if (ports_.opponent_cameras && ports_.racket_pose)
    throw std::invalid_argument("Robot: opponent cameras or an external racket pose, not both");
  // The controller has its own dynamics model of the arm (as it would on hardware).
  arm_model_ = std::make_unique<models::MujocoModel>(
      models::BuildArmDynamicsMjcf(config_.racket, config_.wam, config_.control_dt), "wam_dynamics.xml");
  controller_ = std::make_unique<control::InverseDynamicsController>(arm_model_->model(), config_.controller);
  supervisor_ = std::make_unique<control::SafetySupervisor>(config_.safety.supervisor, config_.wam, config_.table,
                                                            config_.racket, config_.control_period);
  fault_msg_.name.reserve(32);  // fault names are short: assigning one in a tick never allocates
  planner_ = std::make_unique<planning::StrikePlanner>(config_.strike, config_.wam, config_.table, config_.racket,
                                                       std::move(parts.policy), std::move(parts.selector));
  decision_msg_.n_state = decision::kDecisionStateSize;
  decision_msg_.state.resize(decision::kDecisionStateSize);
  if (config_.strike.policy == planning::PolicyKind::kOracle && !ports_.truth)
    throw std::invalid_argument("Robot: the oracle policy needs the simulator's truth (evaluation only)");
  plan_msg_.reason.reserve(64);  // assigned in ticks: reserved here so that it never allocates
  target_msg_.inputs.reserve(prediction::kMaxTargetInputs);
  if (ports_.ball_cameras) {
    const int n = ports_.ball_cameras->num_cameras();
    if (n != static_cast<int>(config_.ball_cameras.size()))
      throw std::invalid_argument("Robot: one calibration per ball camera is needed");
    ball_pipeline_ = std::make_unique<perception::BallPipeline>(config_.ball_cameras.data(), n, config_.ball);
    frame_seq_.assign(n, 0);
    for (auto* v : {&detections_msg_.u, &detections_msg_.v, &detections_msg_.radius_px, &detections_msg_.score})
      v->reserve(kMaxBallCandidates);
  }
  if (ports_.opponent_cameras)
    racket_tracking_ = std::make_unique<RacketTracking>(ports_.opponent_cameras, config_.opponent_cameras,
                                                        config_.racket_tracking, config_.racket, config_.ball_radius,
                                                        config_.seed * 104729u + 3u);
}

Robot::~Robot() = default;

void Robot::Control() {
  const ArmMeasurement& s = ports_.arm->Read();
  const double t = ports_.clock->Now();
  // The reference: the planner's, or the supervisor's stop while it holds a fault (plans refused).
  const bool was_faulted = supervisor_->faulted();
  if (!was_faulted) {
    const planning::JointState& d = planner_->Desired(t);
    q_des_ = d.q;
    qd_des_ = d.qd;
    qdd_des_ = d.qdd;
  } else {
    supervisor_->StopReference(s.q, s.qd, &q_des_, &qd_des_, &qdd_des_);
  }
  const control::ControllerOutput* out = &controller_->Compute(s.q, s.qd, q_des_, qd_des_, qdd_des_);
  control::SafetyTick tick;
  tick.t = t;
  tick.q = &s.q;
  tick.qd = &s.qd;
  tick.q_des = &q_des_;
  tick.qd_des = &qd_des_;
  tick.qdd_des = &qdd_des_;
  tick.torque = &out->torque;
  tick.stroke_running = !was_faulted && planner_->phase() == planning::Phase::kHitting &&
                        t < planner_->sequencer().hit_time();
  tick.ball_age = t - last_ball_t_;
  if (supervisor_->Check(tick) && !was_faulted) {
    // Entered this tick: this very command is already the stop's.
    PublishFault(true, t);
    supervisor_->StopReference(s.q, s.qd, &q_des_, &qd_des_, &qdd_des_);
    out = &controller_->Compute(supervisor_->last_finite_q(), supervisor_->last_finite_qd(), q_des_, qd_des_,
                                qdd_des_);
  } else if (was_faulted && !s.q.allFinite()) {
    out = &controller_->Compute(supervisor_->last_finite_q(), supervisor_->last_finite_qd(), q_des_, qd_des_,
                                qdd_des_);
  }
  // The last line: a command that is still not finite is no command at all.
  command_ = out->torque;
  if (!command_.allFinite()) command_.setZero();
  ports_.arm->CommandTorque(command_);
  for (int j = 0; j < 7; ++j)
    max_torque_ratio_ = std::max(max_torque_ratio_, std::abs(command_[j]) / config_.wam.torque_limit[j]);

  const int64_t utime = wire::ToUtime(t);
  robot_command_.utime = utime;
  robot_command_.mode = ttbot_msgs::robot_command_t::MODE_TRACK;
  robot_state_.utime = utime;
  for (int j = 0; j < 7; ++j) {
    robot_command_.torque[j] = command_[j];
    robot_command_.q_des[j] = q_des_[j];
    robot_command_.qd_des[j] = qd_des_[j];
    robot_command_.qdd_des[j] = qdd_des_[j];
    robot_state_.q[j] = s.q[j];
    robot_state_.qd[j] = s.qd[j];
    robot_state_.torque[j] = command_[j];
    robot_state_.q_des[j] = q_des_[j];
    robot_state_.qd_des[j] = qd_des_[j];
  }
  const bool faulted = supervisor_->faulted();
  robot_state_.phase = faulted ? static_cast<int8_t>(planning::Phase::kSafeStop) : static_cast<int8_t>(planner_->phase());
  robot_state_.fault_flags = (out->any_saturated ? ttbot_msgs::robot_state_t::FAULT_TORQUE_SATURATED : 0) |
                             (planner_->refused() ? ttbot_msgs::robot_state_t::FAULT_UNSAFE_PLAN : 0) |
                             (faulted ? ttbot_msgs::robot_state_t::FAULT_SUPERVISOR : 0);
  // The racket where the robot's own kinematics puts it (its measured joints).
  kinematics::WamFrames frames;
  kinematics::WamForwardKinematics(supervisor_->last_finite_q(), config_.wam.base(), config_.wam.tool(), &frames);
  wire::CopyVec3(frames.tool.translation(), robot_state_.racket_pos);
  wire::CopyVec3(frames.tool.linear().col(2), robot_state_.racket_normal);
  own_reward_.OnControl(t, frames, supervisor_->last_finite_qd());
  publisher_->Publish(wire::kRobotState, robot_state_);
  publisher_->Publish(wire::kRobotCommand, robot_command_);
}

void Robot::PublishFault(bool active, double t) {
  const control::SafetyVerdict& f = supervisor_->fault();
  fault_msg_.utime = wire::ToUtime(t);
  fault_msg_.active = active;
  fault_msg_.fault = static_cast<int8_t>(f.fault);
  fault_msg_.name = control::SafetyFaultName(f.fault);  // fits the reserved capacity: no allocation
  fault_msg_.index = static_cast<int16_t>(f.index);
  fault_msg_.value = f.value;
  fault_msg_.limit = f.limit;
  fault_msg_.fault_utime = wire::ToUtime(f.t);
  fault_msg_.count = static_cast<int32_t>(supervisor_->faults());
  publisher_->Publish(wire::kFault, fault_msg_);
}

bool Robot::Reset() {
  if (!supervisor_->faulted()) return true;
  const double t = ports_.clock->Now();
  if (!supervisor_->Reset(t)) return false;
  // Back to the awaiting pose from where the arm came to rest; the flight that was being played
  // gets no new plan.
  planning::JointState rest;
  rest.q = q_des_;
  planner_->RecoverFrom(rest, t, config_.safety.recover_duration_s);
  PublishFault(false, t);
  return true;
}

void Robot::PublishDetections(const BallFrameSet& set) {
  for (int c = 0; c < set.n_cameras; ++c) {
    if (set.candidates[c].n < 0) continue;
    wire::FillBallDetections(set.t, c, frame_seq_[c]++, set.candidates[c], &detections_msg_);
    publisher_->Publish(wire::kBallDetections, detections_msg_);
  }
}

bool Robot::PerceiveBall(double now, bool lockstep, prediction::BallSample* est, int* flight_id) {
  // On the realtime clock a late tick can read the clock the previous one read (the world has not
  // stepped since): nothing new has been exposed, and a second frame set at that time would be a
  // repeat of one already seen.
  if (now <= last_camera_tick_t_) return false;
  last_camera_tick_t_ = now;
  BallCameraPort& cams = *ports_.ball_cameras;
  const int nc = cams.num_cameras();
  BallFrameSet set;
  const bool got = cams.Take(now, lockstep, &set);
  if (got) {
    PublishDetections(set);
    ball_pipeline_->Process(set.t, set.candidates);
  }
  // Where each camera should see the ball at the next exposure (its region of interest).
  std::array<Eigen::Vector2d, perception::BallPipeline::kMaxCameras> hints;
  std::array<bool, perception::BallPipeline::kMaxCameras> hinted{};
  ball_pipeline_->PredictPixels(now, nc, hints.data(), hinted.data());
  cams.Expose(now, hints.data(), hinted.data());
  if (!got) return false;

  const perception::FrameSetResult& r = ball_pipeline_->last();
  // TT_BALL_POSITION: the points that are the ball's (a new track's first points once it is one).
  const double sigma = config_.ball.filter.measurement_sigma;
  for (int i = 0; i < r.released_n; ++i) {
    const auto& p = r.released[i];
    wire::FillBallPosition(p.t, p.point, p.camera_mask, p.rms_px, sigma, &position_msg_);
    publisher_->Publish(wire::kBallPosition, position_msg_);
  }
  if (r.point_ok) {
    wire::FillBallPosition(set.t, r.point.point, r.camera_mask, r.point.rms_reprojection_px, sigma, &position_msg_);
    publisher_->Publish(wire::kBallPosition, position_msg_);
  }
  if (!r.have_state) return false;
  incoming_.OnBallState(set.t, r.flight_id, r.state.pos, r.state.vel);
  const int8_t source = config_.ball.filter.estimator == perception::BallEstimator::kPolyfit
                            ? ttbot_msgs::ball_state_t::SOURCE_POLYNOMIAL
                            : ttbot_msgs::ball_state_t::SOURCE_KALMAN;
  wire::FillBallState(set.t, r.state, source, incoming_.flight_id(), &state_msg_);
  publisher_->Publish(wire::kBallState, state_msg_);
  ball_history_.Add(state_msg_.utime, r.state.pos, r.state.vel);
  est->t = set.t;
  est->pos = r.state.pos;
  est->vel = r.state.vel;
  est->spin = r.state.spin;  // the predictor uses the Magnus term (and the spin-aware bounce) when non-zero
  *flight_id = r.flight_id;
  return true;
}

bool Robot::SenseBall(double now, prediction::BallSample* est, int* flight_id) {
  ExternalBallState e;
  if (!ports_.ball_state->Sense(now, &e)) return false;
  perception::BallEstimate s;
  s.pos = e.state.pos;
  s.vel = e.state.vel;
  for (int i = 0; i < 3; ++i) {
    s.cov(i, i) = e.position_sigma * e.position_sigma;
    s.cov(i + 3, i + 3) = e.velocity_sigma * e.velocity_sigma;
  }
  incoming_.OnBallState(now, e.flight_id, s.pos, s.vel);
  wire::FillBallState(now, s, ttbot_msgs::ball_state_t::SOURCE_TRUTH_PLUS_NOISE, incoming_.flight_id(), &state_msg_);
  publisher_->Publish(wire::kBallState, state_msg_);
  ball_history_.Add(state_msg_.utime, s.pos, s.vel);
  *est = e.state;
  est->spin.setZero();  // not observed
  *flight_id = e.flight_id;
  return true;
}

bool Robot::BallCameras(bool lockstep) {
  const double now = ports_.clock->Now();
  prediction::BallSample est;
  int track = 0;  // perception's (or the source's) count of flights
  const bool have = ball_pipeline_ ? PerceiveBall(now, lockstep, &est, &track) : SenseBall(now, &est, &track);
  if (!have) return false;
  last_ball_t_ = est.t;
  have_ball_ = true;
  ball_pos_ = est.pos;
  ball_vel_ = est.vel;
  own_reward_.OnBall(est.t, incoming_.open() ? incoming_.flight_id() : 0, est.pos, est.vel);

  // The striking pipeline replans from every ball state; while the supervisor holds a fault, plans are refused.
  if (supervisor_->faulted()) return false;
  prediction::StrikingPoint truth;
  bool have_truth = false;
  if (planner_->needs_truth() && planner_->deciding())
    have_truth = ports_.truth->TruePlaneCrossing(config_.strike.prediction.hitting_plane_x,
                                                 config_.strike.prediction.horizon, &truth);
  FillDecisionContext(est.t, &context_);
  const bool planned = planner_->OnBallState(est, track, &context_, have_truth ? &truth : nullptr);
  if (planner_->decision_taken()) PublishDecision();
  if (!planned) return false;
  // Every plan's striking point counts, taken or not: one the arm cannot reach in time (or at
  // all) earns what the racket did there, which teaches the database not to choose it.
  own_reward_.OnPlan(planner_->plan().flight_id, planner_->plan().hit_time);
  wire::FillStrikePlan(now, planner_->plan(), &plan_msg_);
  publisher_->Publish(wire::kStrikePlan, plan_msg_);
  return true;
}

void Robot::FillDecisionContext(double t, decision::DecisionInput* in) const {
  *in = decision::DecisionInput{};
  in->t = t;
  in->flight_id = incoming_.flight_id();
  in->flight_start_t = incoming_.flight_start_t();
  in->has_racket = have_racket_;
  in->racket_center = racket_center_;
  in->racket_normal = racket_normal_;
  in->racket_velocity = racket_velocity_;
  in->racket_confidence = racket_confidence_;
  in->has_ball = have_ball_;
  in->ball_pos = ball_pos_;
  in->ball_vel = ball_vel_;
  const ArmMeasurement& arm = ports_.arm->Read();
  in->q = arm.q;
  in->qd = arm.qd;
  in->phase = static_cast<int>(planner_->phase());
  in->has_swing = incoming_.has_swing();
  in->time_since_swing = incoming_.has_swing() ? t - incoming_.swing_t() : 0.0;
  in->target = target_;
}

void Robot::PublishDecision() {
  const planning::DecisionStep& s = planner_->last_decision();
  decision_msg_.utime = wire::ToUtime(ports_.clock->Now());
  decision_msg_.observation_utime = wire::ToUtime(s.input.t);
  decision_msg_.flight_id = s.input.flight_id;
  decision_msg_.step_source = s.input.from_racket_frame ? ttbot_msgs::decision_t::SOURCE_RACKET_FRAME
                                                        : ttbot_msgs::decision_t::SOURCE_BALL_STATE;
  decision::DecisionStateVector(s.input, decision_msg_.state.data());
  decision_msg_.action = static_cast<int8_t>(decision::ActionOf(s.decision));
  decision_msg_.applied = s.applied;
  decision_msg_.explore = s.decision.explore;
  decision_msg_.policy_version = planner_->policy().version();
  publisher_->Publish(wire::kDecision, decision_msg_);
  ++decisions_;
}

void Robot::OnRacketSeen(double t, const Eigen::Vector3d& center, const Eigen::Vector3d& normal,
                         const Eigen::Vector3d& velocity, double confidence) {
  have_racket_ = true;
  racket_t_ = t;
  racket_center_ = center;
  racket_normal_ = normal;
  racket_velocity_ = velocity;
  racket_confidence_ = confidence;
}

void Robot::PredictTarget(double frame_t, bool seen) {
  prediction::TargetObservation obs;
  obs.t = frame_t;
  obs.has_racket = seen;  // this frame's pose, not an older one
  obs.racket_center = racket_center_;
  obs.racket_normal = racket_normal_;
  obs.racket_velocity = racket_velocity_;
  obs.racket_confidence = racket_confidence_;
  const int64_t frame_utime = wire::ToUtime(frame_t);
  BallStateHistory::Entry ball;
  obs.has_ball = ball_history_.LatestAtOrBefore(frame_utime, &ball);
  obs.ball_pos = ball.pos;
  obs.ball_vel = ball.vel;
  // The latest perceived swing start, as the training samples have it (not the window's, which
  // keeps an earlier start once its ball is bound: 42 % of a rally run's predictions differed).
  obs.has_swing = incoming_.swing_seen();
  obs.time_since_swing = obs.has_swing ? frame_t - incoming_.latest_swing_t() : 0.0;
  target_predictor_->Predict(obs, &target_);
  if (!target_predictor_->has_model()) return;
  double inputs[prediction::kMaxTargetInputs];
  const int n = target_.valid ? target_predictor_->Inputs(obs, inputs) : 0;
  wire::FillTargetPrediction(frame_utime, incoming_.flight_id(), seen ? frame_utime : -1, obs.has_ball ? ball.utime : -1,
                             obs.time_since_swing, target_, inputs, n, &target_msg_);
  publisher_->Publish(wire::kTargetPrediction, target_msg_);
  ++target_predictions_;
}

void Robot::OnStrokeOutcome(const prediction::StrokeOutcomeReport& outcome) { planner_->OnOutcome(outcome); }

void Robot::RacketCameras(bool lockstep) {
  const double now = ports_.clock->Now();
  bool frame = false;   // a racket frame was observed this tick
  double frame_t = now;  // its exposure time
  bool seen = false;
  if (racket_tracking_) {
    perception::RacketPoseEstimate e;
    frame = racket_tracking_->Collect(lockstep, &e);
    if (frame) frame_t = e.t;
    if (frame && e.ok) {
      seen = true;
      OnRacketSeen(e.t, e.center, e.normal, e.velocity, e.confidence);
      wire::FillRacketPose(e, &racket_msg_);
      racket_msg_.model_version = racket_tracking_->collected_model_version();
      publisher_->Publish(wire::kOpponentRacket, racket_msg_);
    }
    if (model_updates_)
      model_updates_->BetweenFrames(
          {racket_tracking_.get(), &target_predictor_, planner_->policy_slot(), planner_->selector_slot()}, now);
    // The ball as perception has it at this frame (the filter's prediction), to keep it out of the racket.
    perception::BallEstimate ball;
    const bool have_ball = ball_pipeline_ &&
                           ball_pipeline_->filter().status() == perception::BallFilter::Status::kTracking &&
                           now >= ball_pipeline_->filter().time() && ball_pipeline_->filter().Predict(now, &ball);
    racket_tracking_->Submit(now, have_ball ? &ball.pos : nullptr);
  } else {
    if (model_updates_)
      model_updates_->BetweenFrames({nullptr, &target_predictor_, planner_->policy_slot(), planner_->selector_slot()}, now);
    ExternalRacketPose p;
    if (ports_.racket_pose && ports_.racket_pose->Sense(now, &p)) {
      frame = seen = true;
      frame_t = p.t;
      OnRacketSeen(p.t, p.center, p.normal, p.velocity, 1.0);
      racket_msg_ = ttbot_msgs::racket_pose_t{};
      racket_msg_.utime = wire::ToUtime(p.t);
      racket_msg_.owner = ttbot_msgs::racket_pose_t::OWNER_OPPONENT;
      racket_msg_.source = ttbot_msgs::racket_pose_t::SOURCE_TRUTH_PLUS_NOISE;
      wire::CopyVec3(p.center, racket_msg_.center);
      wire::CopyVec3(p.normal, racket_msg_.normal);
      wire::CopyVec3(p.velocity, racket_msg_.velocity);
      racket_msg_.confidence = 1.0;
      racket_msg_.model_version = -1;  // no CRF involved
      publisher_->Publish(wire::kOpponentRacket, racket_msg_);
    }
  }
  if (!frame) return;
  incoming_.OnRacketFrame(frame_t, seen, racket_velocity_.norm());

  if (!incoming_.open()) return;
  PredictTarget(frame_t, seen);
  // A decision step while the policy has not moved for this ball; its context carries target_.
  if (planner_->decided(incoming_.flight_id()) || supervisor_->faulted()) return;
  FillDecisionContext(frame_t, &context_);
  if (planner_->needs_truth()) {
    prediction::StrikingPoint truth;
    context_.has_true_hit = ports_.truth->TruePlaneCrossing(config_.strike.prediction.hitting_plane_x,
                                                            config_.strike.prediction.horizon, &truth);
    if (context_.has_true_hit) context_.true_hit = truth;
  }
  if (planner_->DecideAt(now, &context_)) PublishDecision();
}

}  // namespace ttbot::robot
