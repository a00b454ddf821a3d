#include "robot/robot.h"

#include <cmath>
#include <stdexcept>

#include "kinematics/wam_dh.h"
#include "models/wam_mjcf.h"
#include "wire/channels.h"
#include "wire/robot_messages.h"

namespace ttbot::robot {
namespace {
constexpr int kMaxCandidates = 8;  // per camera and frame set, as the ball ports deliver them
}  // namespace

Robot::Robot(const RobotConfig& config, const RobotPorts& ports, wire::Publisher* publisher)
    : config_(config), ports_(ports), publisher_(publisher) {
  if (!ports_.clock || !ports_.arm || !publisher_) throw std::invalid_argument("Robot: a clock, an arm and a wire are needed");
  if (!ports_.ball_cameras == !ports_.ball_state)
    throw std::invalid_argument("Robot: exactly one of ball cameras and an external ball state is needed");
  if (ports_.opponent_cameras && ports_.racket_pose)
    throw std::invalid_argument("Robot: opponent cameras or an external racket pose, not both");
  // The controller has its own dynamics model of the arm (as it would on hardware).
  arm_model_ = std::make_unique<models::MujocoModel>(
      models::BuildArmDynamicsMjcf(config_.racket, config_.wam, config_.control_dt), "wam_dynamics.xml");
  controller_ = std::make_unique<control::InverseDynamicsController>(arm_model_->model(), config_.controller);
  planner_ = std::make_unique<planning::StrikePlanner>(config_.strike, config_.wam, config_.table, config_.racket);
  if (config_.strike.policy == planning::PolicyKind::kOracle && !ports_.truth)
    throw std::invalid_argument("Robot: the oracle policy needs the simulator's truth (evaluation only)");
  plan_msg_.reason.reserve(64);  // assigned in ticks: reserved here so that it never allocates
  if (ports_.ball_cameras) {
    const int n = ports_.ball_cameras->num_cameras();
    if (n != static_cast<int>(config_.ball_cameras.size()))
      throw std::invalid_argument("Robot: one calibration per ball camera is needed");
    ball_pipeline_ = std::make_unique<perception::BallPipeline>(config_.ball_cameras.data(), n, config_.ball);
    frame_seq_.assign(n, 0);
    for (auto* v : {&detections_msg_.u, &detections_msg_.v, &detections_msg_.radius_px, &detections_msg_.score})
      v->reserve(kMaxCandidates);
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
  const planning::JointState& d = planner_->Desired(t);
  const auto& out = controller_->Compute(s.q, s.qd, d.q, d.qd, d.qdd);
  ports_.arm->CommandTorque(out.torque);
  for (int j = 0; j < 7; ++j)
    max_torque_ratio_ = std::max(max_torque_ratio_, std::abs(out.torque[j]) / config_.wam.torque_limit[j]);

  const int64_t utime = wire::ToUtime(t);
  robot_command_.utime = utime;
  robot_command_.mode = ttbot_msgs::robot_command_t::MODE_TRACK;
  robot_state_.utime = utime;
  for (int j = 0; j < 7; ++j) {
    robot_command_.torque[j] = out.torque[j];
    robot_command_.q_des[j] = d.q[j];
    robot_command_.qd_des[j] = d.qd[j];
    robot_command_.qdd_des[j] = d.qdd[j];
    robot_state_.q[j] = s.q[j];
    robot_state_.qd[j] = s.qd[j];
    robot_state_.torque[j] = out.torque[j];
    robot_state_.q_des[j] = d.q[j];
    robot_state_.qd_des[j] = d.qd[j];
  }
  robot_state_.phase = static_cast<int8_t>(planner_->phase());
  robot_state_.fault_flags = (out.any_saturated ? ttbot_msgs::robot_state_t::FAULT_TORQUE_SATURATED : 0) |
                             (planner_->refused() ? ttbot_msgs::robot_state_t::FAULT_UNSAFE_PLAN : 0);
  // The racket where the robot's own kinematics puts it (its measured joints).
  kinematics::WamFrames frames;
  kinematics::WamForwardKinematics(s.q, config_.wam.base(), config_.wam.tool(), &frames);
  wire::CopyVec3(frames.tool.translation(), robot_state_.racket_pos);
  wire::CopyVec3(frames.tool.linear().col(2), robot_state_.racket_normal);
  publisher_->Publish(wire::kRobotState, robot_state_);
  publisher_->Publish(wire::kRobotCommand, robot_command_);
}

void Robot::PublishDetections(const BallFrameSet& set) {
  for (int c = 0; c < set.n_cameras; ++c) {
    if (set.candidates[c].n < 0) continue;
    wire::FillBallDetections(set.t, c, frame_seq_[c]++, set.candidates[c], &detections_msg_);
    publisher_->Publish(wire::kBallDetections, detections_msg_);
  }
}

bool Robot::PerceiveBall(double now, bool lockstep, prediction::BallSample* est, int* flight_id) {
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
  for (int c = 0; c < nc; ++c) hinted[c] = ball_pipeline_->PredictPixel(c, now, &hints[c]);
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
  const int8_t source = config_.ball.filter.estimator == perception::BallEstimator::kPolyfit
                            ? ttbot_msgs::ball_state_t::SOURCE_POLYNOMIAL
                            : ttbot_msgs::ball_state_t::SOURCE_KALMAN;
  wire::FillBallState(set.t, r.state, source, r.flight_id, &state_msg_);
  publisher_->Publish(wire::kBallState, state_msg_);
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
  wire::FillBallState(now, s, ttbot_msgs::ball_state_t::SOURCE_TRUTH_PLUS_NOISE, e.flight_id, &state_msg_);
  publisher_->Publish(wire::kBallState, state_msg_);
  *est = e.state;
  est->spin.setZero();  // not observed
  *flight_id = e.flight_id;
  return true;
}

bool Robot::BallCameras(bool lockstep) {
  const double now = ports_.clock->Now();
  prediction::BallSample est;
  int flight_id = 0;
  const bool have = ball_pipeline_ ? PerceiveBall(now, lockstep, &est, &flight_id) : SenseBall(now, &est, &flight_id);
  if (!have) return false;

  // The striking pipeline replans from every ball state.
  prediction::StrikingPoint truth;
  bool have_truth = false;
  if (planner_->needs_truth() && planner_->deciding())
    have_truth = ports_.truth->TruePlaneCrossing(config_.strike.prediction.hitting_plane_x,
                                                 config_.strike.prediction.horizon, &truth);
  if (!planner_->OnBallState(est, flight_id, have_truth ? &truth : nullptr)) return false;
  wire::FillStrikePlan(now, planner_->plan(), &plan_msg_);
  publisher_->Publish(wire::kStrikePlan, plan_msg_);
  return true;
}

void Robot::RacketCameras(bool lockstep) {
  const double now = ports_.clock->Now();
  if (racket_tracking_) {
    perception::RacketPoseEstimate e;
    if (racket_tracking_->Collect(lockstep, &e) && e.ok) {
      wire::FillRacketPose(e, &racket_msg_);
      publisher_->Publish(wire::kOpponentRacket, racket_msg_);
    }
    // The ball as perception has it at this frame (the filter's prediction), to keep it out of the racket.
    perception::BallEstimate ball;
    const bool have_ball = ball_pipeline_ &&
                           ball_pipeline_->filter().status() == perception::BallFilter::Status::kTracking &&
                           now >= ball_pipeline_->filter().time() && ball_pipeline_->filter().Predict(now, &ball);
    racket_tracking_->Submit(now, have_ball ? &ball.pos : nullptr);
    return;
  }
  ExternalRacketPose p;
  if (!ports_.racket_pose || !ports_.racket_pose->Sense(now, &p)) return;
  racket_msg_ = ttbot_msgs::racket_pose_t{};
  racket_msg_.utime = wire::ToUtime(p.t);
  racket_msg_.owner = ttbot_msgs::racket_pose_t::OWNER_OPPONENT;
  racket_msg_.source = ttbot_msgs::racket_pose_t::SOURCE_TRUTH_PLUS_NOISE;
  wire::CopyVec3(p.center, racket_msg_.center);
  wire::CopyVec3(p.normal, racket_msg_.normal);
  wire::CopyVec3(p.velocity, racket_msg_.velocity);
  racket_msg_.confidence = 1.0;
  publisher_->Publish(wire::kOpponentRacket, racket_msg_);
}

}  // namespace ttbot::robot
