#include "rt/system.h"

#include <sched.h>
#include <sys/mman.h>

#include <cmath>
#include <cstdio>
#include <sstream>

#include <ttbot_msgs/ball_state_t.hpp>
#include <ttbot_msgs/ball_truth_t.hpp>
#include <ttbot_msgs/racket_pose_t.hpp>

#include "perception/calibration_io.h"
#include "wire/channels.h"
#include "world/scene_mjcf.h"

namespace ttbot::rt {
namespace {

// Seconds on the simulation clock to the wire's microseconds.
int64_t ToUtime(double t) { return static_cast<int64_t>(std::llround(t * 1e6)); }

void CopyVec3(const Eigen::Vector3d& v, double out[3]) {
  for (int i = 0; i < 3; ++i) out[i] = v[i];
}

ttbot_msgs::racket_pose_t TruePose(const world::RacketState& r, int8_t owner, int64_t utime) {
  ttbot_msgs::racket_pose_t m{};
  m.utime = utime;
  m.owner = owner;
  m.source = ttbot_msgs::racket_pose_t::SOURCE_TRUTH;
  CopyVec3(r.center, m.center);
  CopyVec3(r.normal, m.normal);
  CopyVec3(r.velocity, m.velocity);
  m.confidence = 1.0;
  m.model_version = -1;  // [models pushed over LCM] no CRF model involved
  return m;
}

void ApplySchedulingPolicy(const ExecutiveConfig& c) {
  if (c.lock_memory && mlockall(MCL_CURRENT | MCL_FUTURE) != 0)
    std::fprintf(stderr, "ttbot-rt: mlockall not permitted; page faults may delay ticks\n");
  if (c.rt_priority > 0) {
    sched_param p{};
    p.sched_priority = c.rt_priority;
    if (sched_setscheduler(0, SCHED_FIFO, &p) != 0)
      std::fprintf(stderr, "ttbot-rt: SCHED_FIFO %d not permitted; normal scheduling\n", c.rt_priority);
  }
  if (c.cpu >= 0) {
    cpu_set_t set;
    CPU_ZERO(&set);
    CPU_SET(c.cpu, &set);
    if (sched_setaffinity(0, sizeof(set), &set) != 0)
      std::fprintf(stderr, "ttbot-rt: cannot pin to CPU %d\n", c.cpu);
  }
}

}  // namespace

System::System(const SystemConfig& config, const RunOptions& options)
    : config_(config),
      options_(options),
      executive_(ParseClockMode(config.executive.clock), static_cast<int64_t>(config.executive.spin_us * 1e3)),
      sensing_rng_(static_cast<uint64_t>(config.executive.seed) ^ 0x5e45ull) {
  const double dt = 1.0 / config_.executive.physics_hz;
  world_ = std::make_unique<world::World>(config_.world, dt, static_cast<uint64_t>(config_.executive.seed));
  // The controller has its own dynamics model of the arm (as it would on hardware), built from
  // the same WamConfig as the simulated arm.
  arm_model_ = std::make_unique<world::MujocoModel>(
      world::BuildArmDynamicsMjcf(config_.world.racket, config_.world.wam, dt), "wam_dynamics.xml");
  controller_ = std::make_unique<control::InverseDynamicsController>(arm_model_->model(), config_.controller);
  publisher_ = std::make_unique<wire::Publisher>(config_.lcm.url, options_.log_path, config_.lcm.queue_capacity);
  commands_ = std::make_unique<wire::CommandListener>(publisher_->lcm());
  planner_ = std::make_unique<planning::StrikePlanner>(config_.strike, config_.world.wam, config_.world.table,
                                                       config_.world.racket);
  judge_ = std::make_unique<world::StrokeJudge>(config_.world.table, config_.reward, config_.world.ball.nominal.radius);
  plan_msg_.reason.reserve(64);  // assigned in ticks: reserved here so that it never allocates
  SetUpPerception();
  // [models pushed over LCM] on their own LCM instance and thread
  models_ = std::make_unique<LiveModels>(config_.lcm.url, config_.world.cameras.opponent_cameras,
                                         racket_perception_.get());
  if (config_.world.opponent.enabled) {
    referee_ = std::make_unique<opponent::RallyReferee>(config_.world, config_.strike.prediction, config_.strike.hitting,
                                                        static_cast<uint64_t>(config_.executive.seed));
    opponent_stroke_msg_.player = rally_msg_.player = referee_->profile().name;
    opponent_stroke_msg_.player.reserve(64);
    rally_msg_.player.reserve(64);
  }

  const auto& e = config_.executive;
  executive_.AddTask("control", e.control_hz, [this](const Tick& t) { Control(t); });
  executive_.AddTask("ball_cameras", e.ball_camera_hz, [this](const Tick& t) { BallCameras(t); });
  executive_.AddTask("racket_cameras", e.racket_camera_hz, [this](const Tick& t) { RacketCameras(t); });
  executive_.AddTask("stats", e.stats_hz, [this](const Tick& t) { Stats(t); });
  // Physics catches up after a stall, so simulated time stays locked to the wall clock.
  executive_.AddTask("physics", e.physics_hz, [this](const Tick& t) { Physics(t); }, /*catch_up=*/true);

  // Variable-length message fields are sized once here, so ticks never allocate.
  const int n = executive_.num_tasks();
  loop_stats_.n_tasks = static_cast<int16_t>(n);
  loop_stats_.name.resize(n);
  for (int i = 0; i < n; ++i) loop_stats_.name[i] = executive_.task_name(i);
  loop_stats_.rate_hz.resize(n);
  loop_stats_.ticks.resize(n);
  loop_stats_.period_error_mean_ms.resize(n);
  loop_stats_.period_error_p99_ms.resize(n);
  loop_stats_.period_error_max_ms.resize(n);
  loop_stats_.exec_time_mean_ms.resize(n);
  loop_stats_.exec_time_max_ms.resize(n);
  loop_stats_.missed.resize(n);
  models_->SizeInputs(&loop_stats_);  // [models pushed over LCM] TT_CONTROL, then every model channel
}

void System::SetUpPerception() {
  const auto& p = config_.perception;
  const auto& rig = config_.world.cameras.ball_cameras;
  // Perception sees the cameras through their calibrations; the simulated cameras are the rig.
  ball_cameras_ = perception::ReadRigCalibrations(p.calibration_dir, rig);
  if (p.racket.source != "truth_plus_noise")
    racket_perception_ = std::make_unique<RacketPerception>(
        config_.world.cameras.opponent_cameras,
        perception::ReadRigCalibrations(p.calibration_dir, config_.world.cameras.opponent_cameras), p.racket,
        config_.world.table, config_.world.racket, config_.world.ball.nominal.radius,
        static_cast<uint64_t>(config_.executive.seed) * 104729u + 3u);
  if (p.ball_source == "projected")
    for (size_t c = 0; c < rig.size(); ++c) {
      imaging::ProjectedBallConfig projected = p.projected;
      projected.dead_after_s = static_cast<int>(c) == p.dead_ball_camera ? p.camera_dies_at_s : -1.0;
      projected_cameras_.push_back(std::make_unique<imaging::ProjectedBallCamera>(
          perception::CameraModel::FromConfig(rig[c]), config_.world.ball.nominal.radius, projected,
          static_cast<uint64_t>(config_.executive.seed) * 7919u + 101u * c + 17u));
    }
  if (p.ball_source == "truth_plus_noise") return;
  if (p.ball_source == "images")
    ball_frames_ = std::make_unique<BallCameraFrames>(
        rig, config_.world.table, config_.world.ball.nominal.radius, p.images, p.detector, config_.world.racket,
        p.racket.figure, p.dead_ball_camera, p.camera_dies_at_s, static_cast<uint64_t>(config_.executive.seed) * 7u + 1u);
  ball_pipeline_ = std::make_unique<perception::BallPipeline>(ball_cameras_.data(), static_cast<int>(rig.size()), p.ball);
  candidates_.resize(rig.size());
  camera_candidates_.resize(rig.size());
  frame_seq_.assign(rig.size(), 0);
  for (auto* v : {&detections_msg_.u, &detections_msg_.v, &detections_msg_.radius_px, &detections_msg_.score})
    v->reserve(kMaxCandidates);
}

System::~System() {
  models_.reset();    // [models pushed over LCM] stop the model listener while the perception it built for exists
  commands_.reset();  // stop the listener before the publisher destroys the LCM instance
  publisher_.reset();
}

int64_t System::utime() const { return ToUtime(world_->time()); }

void System::Run(const std::atomic<bool>* stop) {
  ApplySchedulingPolicy(config_.executive);
  run_wall_start_ns_ = MonotonicNowNs();
  last_status_wall_ns_ = run_wall_start_ns_;
  std::atomic<bool> stop_now{false};
  executive_.Run(config_.executive.duration_s, &stop_now, [&] {
    if ((stop && stop->load()) || commands_->shutdown_requested()) stop_now.store(true);
    for (int n = commands_->TakeServeRequests(); n > 0; --n) world_->ServeNow();
    world_->set_serving(commands_->running() && !referee_);  // rallies: the opponent plays, the launcher rests
    if (executive_.mode() == ClockMode::kFast) publisher_->WaitBelow(publisher_->capacity() / 2);
    if (options_.status_interval_s > 0) {
      const int64_t now = MonotonicNowNs();
      if (now - last_status_wall_ns_ >= options_.status_interval_s * 1e9) {
        last_status_wall_ns_ = now;
        const double wall = (now - run_wall_start_ns_) * 1e-9;
        std::fprintf(stderr, "[ttbot-rt] sim %.2f s  wall %.2f s  x%.1f  flights %d  published %llu  dropped %llu\n",
                     world_->time(), wall, world_->time() / std::max(wall, 1e-9), world_->flight_id(),
                     static_cast<unsigned long long>(publisher_->published()),
                     static_cast<unsigned long long>(publisher_->dropped()));
      }
    }
  });
  // A last statistics message, so that a log always ends with the totals.
  FillLoopStats(&loop_stats_);
  publisher_->Publish(wire::kLoopStats, loop_stats_);
  publisher_->Flush();
}

void System::Control(const Tick&) {
  const world::ArmState& s = world_->arm();
  const double t = world_->time();
  const planning::JointState& d = planner_->Desired(t);
  const auto& out = controller_->Compute(s.q, s.qd, d.q, d.qd, d.qdd);
  world_->SetArmTorque(out.torque);
  for (int j = 0; j < 7; ++j)
    max_torque_ratio_ = std::max(max_torque_ratio_, std::abs(out.torque[j]) / config_.world.wam.torque_limit[j]);

  robot_state_.utime = utime();
  for (int j = 0; j < 7; ++j) {
    robot_state_.q[j] = s.q[j];
    robot_state_.qd[j] = s.qd[j];
    robot_state_.torque[j] = out.torque[j];
    robot_state_.q_des[j] = d.q[j];
    robot_state_.qd_des[j] = d.qd[j];
  }
  robot_state_.phase = static_cast<int8_t>(planner_->phase());
  robot_state_.fault_flags = (out.any_saturated ? ttbot_msgs::robot_state_t::FAULT_TORQUE_SATURATED : 0) |
                             (planner_->refused() ? ttbot_msgs::robot_state_t::FAULT_UNSAFE_PLAN : 0);
  const world::RacketState& r = world_->robot_racket();
  if (judge_open_) {
    const world::BallTruth& b = world_->ball();
    judge_->AddSample(t, b.state.pos, b.state.vel, r.center, r.velocity);
  }
  CopyVec3(r.center, robot_state_.racket_pos);
  CopyVec3(r.normal, robot_state_.racket_normal);
  publisher_->Publish(wire::kRobotState, robot_state_);
  publisher_->Publish(wire::kRobotRacket, TruePose(r, ttbot_msgs::racket_pose_t::OWNER_ROBOT, robot_state_.utime));
}

void System::BallCameras(const Tick&) {
  const world::BallTruth& b = world_->ball();
  ttbot_msgs::ball_truth_t m{};
  m.utime = utime();
  CopyVec3(b.state.pos, m.pos);
  CopyVec3(b.state.vel, m.vel);
  CopyVec3(b.state.spin, m.spin);
  m.flight_id = b.flight_id;
  m.in_play = b.in_play;
  m.last_contact = static_cast<int8_t>(b.last_contact);
  m.k_drag = b.coefficients.k_drag;
  m.k_magnus = b.coefficients.k_magnus;
  publisher_->Publish(wire::kBallTruth, m);

  prediction::BallSample est;
  int flight_id = IncomingBall();
  bool have_state = false;
  if (ball_pipeline_) PerceiveBall(&est, &flight_id, &have_state);
  else SenseBallTruthPlusNoise(&est, &have_state);
  if (!have_state) return;

  // The striking pipeline replans from every ball state.
  prediction::StrikingPoint truth;
  bool have_truth = false;
  if (planner_->needs_truth() && planner_->deciding())
    have_truth = world_->TruthPlaneCrossing(config_.strike.prediction.hitting_plane_x, config_.strike.prediction.horizon,
                                            &truth.t, &truth.pos, &truth.vel);
  if (planner_->OnBallState(est, flight_id, have_truth ? &truth : nullptr)) {
    const planning::StrikePlan& plan = planner_->plan();
    if (plan.used) judge_->SetRequiredBallVelocity(plan.ball_vel_out);
    PublishPlan(plan);
  }
}

void System::PublishDetections(int64_t now, const perception::CameraCandidates* candidates) {
  for (int c = 0; c < static_cast<int>(ball_cameras_.size()); ++c) {
    const int n = candidates[c].n;
    if (n < 0) continue;
    ttbot_msgs::ball_detections_t& m = detections_msg_;
    m.utime = now;
    m.camera_id = static_cast<int16_t>(c);
    m.frame_seq = frame_seq_[c]++;
    m.n = static_cast<int16_t>(n);
    m.u.resize(n);
    m.v.resize(n);
    m.radius_px.resize(n);
    m.score.resize(n);
    for (int k = 0; k < n; ++k) {
      const perception::BallDetection& d = candidates[c].detections[k];
      m.u[k] = d.pixel.x();
      m.v[k] = d.pixel.y();
      m.radius_px[k] = d.radius_px;
      m.score[k] = d.score;
    }
    publisher_->Publish(wire::kBallDetections, m);
  }
}

void System::PerceiveBall(prediction::BallSample* est, int* flight_id, bool* have_state) {
  const world::BallTruth& b = world_->ball();
  const int nc = static_cast<int>(ball_cameras_.size());
  double t = world_->time();
  const perception::CameraCandidates* candidates = camera_candidates_.data();
  if (ball_frames_) {
    // The frame set exposed at the previous ball tick, then the one exposed now.
    const bool got = ball_frames_->Collect(executive_.mode() == ClockMode::kFast);
    if (got) {
      t = ball_frames_->t();
      candidates = ball_frames_->candidates();
      PublishDetections(ToUtime(t), candidates);
    }
    std::array<Eigen::Vector2d, BallCameraFrames::kMaxCameras> hints;
    std::array<bool, BallCameraFrames::kMaxCameras> hinted{};
    if (got) ball_pipeline_->Process(t, candidates);
    for (int c = 0; c < nc; ++c) hinted[c] = ball_pipeline_->PredictPixel(c, world_->time(), &hints[c]);
    ball_frames_->Submit(world_->time(), b, world_->opponent_racket(), hints.data(), hinted.data());
    if (!got) return;
  } else {
    for (int c = 0; c < nc; ++c) {
      const int n = projected_cameras_[c]->Detect(t, b.state.pos, b.in_play, candidates_[c].data(), kMaxCandidates);
      camera_candidates_[c] = {candidates_[c].data(), n};
    }
    PublishDetections(ToUtime(t), candidates);
    ball_pipeline_->Process(t, candidates);
  }
  const int64_t now = ToUtime(t);
  const perception::FrameSetResult& r = ball_pipeline_->last();
  // TT_BALL_POSITION: the points that are the ball's (a new track's first points once it is one).
  const double s2 = config_.perception.ball.filter.measurement_sigma * config_.perception.ball.filter.measurement_sigma;
  const auto publish_point = [&](int64_t utime, const Eigen::Vector3d& p, int mask, double rms) {
    ttbot_msgs::ball_position_t& m = position_msg_;
    m.utime = utime;
    CopyVec3(p, m.pos);
    for (int i = 0; i < 9; ++i) m.cov[i] = i % 4 == 0 ? s2 : 0.0;
    m.camera_mask = static_cast<int16_t>(mask);
    m.reprojection_error_px = rms;
    publisher_->Publish(wire::kBallPosition, m);
  };
  for (int i = 0; i < r.released_n; ++i)
    publish_point(ToUtime(r.released[i].t), r.released[i].point, r.released[i].camera_mask, r.released[i].rms_px);
  if (r.point_ok) publish_point(now, r.point.point, r.camera_mask, r.point.rms_reprojection_px);
  if (!r.have_state) return;
  ttbot_msgs::ball_state_t& e = state_msg_;
  e.utime = now;
  CopyVec3(r.state.pos, e.pos);
  CopyVec3(r.state.vel, e.vel);
  CopyVec3(r.state.spin, e.spin);  // zeros without perception.ball.filter.estimate_spin
  for (int i = 0; i < 36; ++i) e.cov[i] = r.state.cov(i / 6, i % 6);
  e.status = ttbot_msgs::ball_state_t::STATUS_TRACKING;
  e.source = config_.perception.ball.filter.estimator == "polyfit" ? ttbot_msgs::ball_state_t::SOURCE_POLYNOMIAL
                                                                   : ttbot_msgs::ball_state_t::SOURCE_KALMAN;
  e.flight_id = r.flight_id;
  publisher_->Publish(wire::kBallState, e);
  est->t = t;
  est->pos = r.state.pos;
  est->vel = r.state.vel;
  est->spin = r.state.spin;  // the predictor uses the Magnus term (and the spin-aware bounce) when non-zero
  *flight_id = r.flight_id;
  *have_state = true;
}

void System::SenseBallTruthPlusNoise(prediction::BallSample* est, bool* have_state) {
  // Truth plus Gaussian noise (the striking issue's feed). Spin is not observed (zeros).
  const world::BallTruth& b = world_->ball();
  if (!b.in_play) return;
  const auto& s = config_.sensing;
  ttbot_msgs::ball_state_t& e = state_msg_;
  e = ttbot_msgs::ball_state_t{};
  e.utime = utime();
  for (int i = 0; i < 3; ++i) {
    e.pos[i] = b.state.pos[i] + s.ball_position_sigma * sensing_rng_.Normal();
    e.vel[i] = b.state.vel[i] + s.ball_velocity_sigma * sensing_rng_.Normal();
    e.cov[7 * i] = s.ball_position_sigma * s.ball_position_sigma;
    e.cov[7 * (i + 3)] = s.ball_velocity_sigma * s.ball_velocity_sigma;
  }
  e.status = ttbot_msgs::ball_state_t::STATUS_TRACKING;
  e.source = ttbot_msgs::ball_state_t::SOURCE_TRUTH_PLUS_NOISE;
  e.flight_id = b.flight_id;
  publisher_->Publish(wire::kBallState, e);
  est->t = world_->time();
  est->pos = Eigen::Vector3d(e.pos[0], e.pos[1], e.pos[2]);
  est->vel = Eigen::Vector3d(e.vel[0], e.vel[1], e.vel[2]);
  *have_state = true;
}

void System::PublishPlan(const planning::StrikePlan& plan) {
  ttbot_msgs::strike_plan_t& m = plan_msg_;
  m.utime = utime();
  m.plan_id = plan.plan_id;
  m.flight_id = plan.flight_id;
  m.preparation_pose = static_cast<int8_t>(plan.pose);
  m.hit_utime = ToUtime(plan.hit_time);
  CopyVec3(plan.hit_pos, m.hit_pos);
  CopyVec3(plan.ball_vel_in, m.ball_vel_in);
  CopyVec3(plan.racket_normal, m.racket_normal);
  CopyVec3(plan.racket_vel, m.racket_vel);
  for (int j = 0; j < 7; ++j) {
    m.q_hit[j] = plan.hit_state.q[j];
    m.qd_hit[j] = plan.hit_state.qd[j];
  }
  m.feasible = plan.feasible;
  m.safe = plan.safe;
  m.reason.assign(plan.reason);
  publisher_->Publish(wire::kStrikePlan, m);
}

int System::IncomingBall() const { return referee_ ? referee_->incoming_id() : world_->ball().flight_id; }

void System::Physics(const Tick&) {
  if (referee_) referee_->BeforeStep(world_.get());
  world_->Step();
  if (referee_) {
    referee_->AfterStep(*world_, strokes_.returned);
    PublishOpponent();
  }
  const world::BallTruth& b = world_->ball();
  const int incoming = IncomingBall();
  if (incoming != judged_flight_) {
    if (judge_open_) FinishStroke();
    judged_flight_ = incoming;
    judge_->Reset();
    judge_open_ = b.in_play;
    for (int k = 0; k < 6; ++k) contacts_seen_[k] = world_->contacts(static_cast<world::Contact>(k));
    return;
  }
  if (!judge_open_) return;
  for (int k = 1; k < 6; ++k) {
    const auto kind = static_cast<world::Contact>(k);
    const int64_t n = world_->contacts(kind);
    if (n == contacts_seen_[k]) continue;
    contacts_seen_[k] = n;
    judge_->OnContact(world_->time(), kind, b.state.pos);
    // A stroke is decided once the returned ball lands (the rest of its flight cannot change it).
    if (kind == world::Contact::kTable && judge_->Finish().landed) {
      FinishStroke();
      return;
    }
  }
  if (!b.in_play) FinishStroke();
}

void System::PublishOpponent() {
  opponent::StrokeRecord r;
  while (referee_->TakeStroke(&r)) {
    ttbot_msgs::opponent_stroke_t& m = opponent_stroke_msg_;
    const opponent::OpponentStroke& s = r.stroke;
    m.utime = utime();
    m.stroke_id = s.stroke_id;
    m.rally_id = r.rally_id;
    m.flight_id = r.flight_id;
    m.player_index = static_cast<int8_t>(s.player_index);
    m.start_utime = ToUtime(s.start_t);
    m.forward_utime = ToUtime(s.forward_t);
    m.contact_utime = ToUtime(s.contact_t);
    m.late_change = s.late_change;
    m.change_utime = s.late_change ? ToUtime(s.change_t) : 0;
    for (int i = 0; i < 2; ++i) {
      m.first_target[i] = s.first_target[i];
      m.target[i] = s.target[i];
    }
    m.target_region = static_cast<int8_t>(s.target_region);
    m.hit = s.hit;
    m.has_true_hit = s.hit && r.has_true_hit;
    CopyVec3(r.true_hit, m.true_hit);
    CopyVec3(r.true_hit_vel, m.true_hit_vel);
    m.true_hit_utime = m.has_true_hit ? ToUtime(r.true_hit_t) : 0;
    CopyVec3(r.ball_pos, m.ball_pos);
    CopyVec3(r.ball_vel, m.ball_vel);
    publisher_->Publish(wire::kOpponentStroke, m);
  }
  opponent::RallyRecord rally;
  while (referee_->TakeRally(&rally)) {
    ttbot_msgs::rally_t& m = rally_msg_;
    m.utime = utime();
    m.rally_id = rally.rally_id;
    m.player_index = static_cast<int8_t>(referee_->opponent().player_index());
    m.start_utime = ToUtime(rally.start_t);
    m.opponent_strokes = rally.opponent_strokes;
    m.robot_returns = rally.robot_returns;
    m.ended_by = static_cast<int8_t>(rally.ended_by);
    m.first_stroke_id = rally.first_stroke_id;
    publisher_->Publish(wire::kRally, m);
    ++rallies_.rallies;
    rallies_.opponent_strokes += rally.opponent_strokes;
    rallies_.robot_returns += rally.robot_returns;
    ++rallies_.ended_by[rally.ended_by];
  }
}

void System::FinishStroke() {
  judge_open_ = false;
  const world::StrokeOutcome o = judge_->Finish();
  ttbot_msgs::stroke_result_t& m = result_msg_;
  m.utime = utime();
  m.flight_id = judged_flight_;
  m.hit = o.hit;
  m.over_net = o.over_net;
  m.landed = o.landed;
  m.on_opponent_half = o.on_opponent_half;
  m.landing[0] = o.landing.x();
  m.landing[1] = o.landing.y();
  m.min_distance = o.min_distance;
  m.reward = o.reward;
  m.reward_pos = o.reward_pos;
  m.reward_vel = o.reward_vel;
  m.hit_utime = o.hit ? ToUtime(o.hit_time) : 0;
  publisher_->Publish(wire::kStrokeResult, m);

  StrokeTotals& s = strokes_;
  ++s.judged;
  s.hit += o.hit;
  s.over_net += o.over_net;
  s.returned += o.returned;
  s.refused += planner_->refused();  // the planner still follows the ball being judged
  s.reward_sum += o.reward;
  if (o.returned) {
    const auto& target = config_.strike.hitting.target;
    s.landing_error_sum += (o.landing - Eigen::Vector2d(target[0], target[1])).norm();
  }
  if (std::isfinite(o.min_distance)) s.min_distance_sum += o.min_distance;
}

void System::RacketCameras(const Tick&) {
  const world::RacketState& r = world_->opponent_racket();
  ttbot_msgs::racket_pose_t m = TruePose(r, ttbot_msgs::racket_pose_t::OWNER_OPPONENT, utime());
  publisher_->Publish(wire::kOpponentRacketTruth, m);
  models_->PublishRefusals(utime(), publisher_.get());  // [models pushed over LCM]

  if (racket_perception_) {
    perception::RacketPoseEstimate e;
    if (racket_perception_->Collect(executive_.mode() == ClockMode::kFast, &e) && e.ok) {
      ttbot_msgs::racket_pose_t v{};
      v.utime = ToUtime(e.t);
      v.owner = ttbot_msgs::racket_pose_t::OWNER_OPPONENT;
      v.source = ttbot_msgs::racket_pose_t::SOURCE_VISION;
      CopyVec3(e.center, v.center);
      CopyVec3(e.normal, v.normal);
      CopyVec3(e.velocity, v.velocity);
      v.confidence = e.confidence;
      v.camera_mask = static_cast<int16_t>(e.camera_mask);
      v.model_version = racket_perception_->collected_model_version();  // [models pushed over LCM]
      publisher_->Publish(wire::kOpponentRacket, v);
    }
    // [models pushed over LCM] The worker is idle now: a CRF model pushed since is swapped in here.
    models_->SwapRacketTracker(racket_perception_.get(), utime(), publisher_.get());
    // The ball as perception has it at this frame (the filter's prediction), to keep it out of the racket.
    perception::BallEstimate ball;
    const bool have_ball = ball_pipeline_ && ball_pipeline_->filter().status() == perception::BallFilter::Status::kTracking &&
                           world_->time() >= ball_pipeline_->filter().time() &&
                           ball_pipeline_->filter().Predict(world_->time(), &ball);
    racket_perception_->Submit(world_->time(), r, world_->ball().state.pos, world_->ball().in_play,
                               have_ball ? &ball.pos : nullptr);
    return;
  }
  // Truth plus noise on the perception channel (perception.racket.source truth_plus_noise).
  const auto& s = config_.sensing;
  Eigen::Vector3d n = r.normal;
  for (int i = 0; i < 3; ++i) {
    m.center[i] += s.racket_position_sigma * sensing_rng_.Normal();
    m.velocity[i] += s.racket_velocity_sigma * sensing_rng_.Normal();
    n[i] += s.racket_normal_sigma * sensing_rng_.Normal();
  }
  CopyVec3(n.normalized(), m.normal);
  m.source = ttbot_msgs::racket_pose_t::SOURCE_TRUTH_PLUS_NOISE;
  publisher_->Publish(wire::kOpponentRacket, m);
}

void System::FillLoopStats(ttbot_msgs::loop_stats_t* msg) const {
  msg->utime = utime();
  msg->sim_time_s = world_->time();
  msg->wall_time_s = (MonotonicNowNs() - run_wall_start_ns_) * 1e-9;
  msg->clock_mode = executive_.mode() == ClockMode::kRealtime ? ttbot_msgs::loop_stats_t::CLOCK_MODE_REALTIME
                                                               : ttbot_msgs::loop_stats_t::CLOCK_MODE_FAST;
  for (int i = 0; i < executive_.num_tasks(); ++i) {
    const PeriodStats& st = executive_.task_stats(i);
    msg->rate_hz[i] = executive_.task_rate_hz(i);
    msg->ticks[i] = st.ticks();
    msg->period_error_mean_ms[i] = st.lateness_mean_ms();
    msg->period_error_p99_ms[i] = st.lateness_quantile_ms(0.99);
    msg->period_error_max_ms[i] = st.lateness_max_ms();
    msg->exec_time_mean_ms[i] = st.exec_mean_ms();
    msg->exec_time_max_ms[i] = st.exec_max_ms();
    msg->missed[i] = st.missed();
  }
  msg->dropped_messages = static_cast<int64_t>(publisher_->dropped());
  models_->FillInputs(commands_->stats(), msg);  // [models pushed over LCM]
}

void System::Stats(const Tick&) {
  FillLoopStats(&loop_stats_);
  publisher_->Publish(wire::kLoopStats, loop_stats_);
}

std::string System::SummaryJson() const {
  std::ostringstream o;
  o.precision(9);
  o << "{\n  \"clock\": \"" << ClockModeName(executive_.mode()) << "\",\n";
  o << "  \"seed\": " << config_.executive.seed << ",\n";
  o << "  \"sim_time_s\": " << world_->time() << ",\n";
  o << "  \"wall_time_s\": " << executive_.wall_s() << ",\n";
  o << "  \"realtime_factor\": " << world_->time() / std::max(executive_.wall_s(), 1e-12) << ",\n";
  o << "  \"messages\": {\"published\": " << publisher_->published() << ", \"dropped\": " << publisher_->dropped()
    << "},\n";
  o << "  \"world\": {\"flights\": " << world_->flight_id() << ", \"max_torque_ratio\": " << max_torque_ratio_
    << "},\n";
  const StrokeTotals& st = strokes_;
  const double n = std::max<double>(st.judged, 1);
  o << "  \"strokes\": {\"judged\": " << st.judged << ", \"hit\": " << st.hit << ", \"over_net\": " << st.over_net
    << ", \"returned\": " << st.returned << ", \"refused\": " << st.refused
    << ", \"success_rate\": " << st.returned / n << ", \"hit_rate\": " << st.hit / n
    << ", \"mean_reward\": " << st.reward_sum / n
    << ", \"landing_error_mean_m\": " << (st.returned ? st.landing_error_sum / st.returned : 0.0)
    << ", \"min_distance_mean_m\": " << st.min_distance_sum / n << "},\n";
  const RallyTotals& ra = rallies_;
  o << "  \"rallies\": {\"count\": " << ra.rallies << ", \"opponent_strokes\": " << ra.opponent_strokes
    << ", \"robot_returns\": " << ra.robot_returns << ", \"ended_by\": {\"robot_miss\": " << ra.ended_by[0]
    << ", \"opponent_miss\": " << ra.ended_by[1] << ", \"opponent_out\": " << ra.ended_by[2]
    << ", \"timeout\": " << ra.ended_by[3] << "}},\n";
  o << "  \"tasks\": {";
  for (int i = 0; i < executive_.num_tasks(); ++i) {
    const PeriodStats& st = executive_.task_stats(i);
    o << (i ? ",\n" : "\n") << "    \"" << executive_.task_name(i) << "\": {\"rate_hz\": " << executive_.task_rate_hz(i)
      << ", \"ticks\": " << st.ticks() << ", \"period_error_mean_ms\": " << st.lateness_mean_ms()
      << ", \"period_error_p99_ms\": " << st.lateness_quantile_ms(0.99)
      << ", \"period_error_max_ms\": " << st.lateness_max_ms() << ", \"exec_time_mean_ms\": " << st.exec_mean_ms()
      << ", \"exec_time_max_ms\": " << st.exec_max_ms() << ", \"missed\": " << st.missed() << "}";
  }
  o << "\n  }\n}\n";
  return o.str();
}

std::string System::SummaryText() const {
  std::ostringstream o;
  char line[256];
  std::snprintf(line, sizeof(line), "ttbot-rt: %s clock, %.3f s simulated in %.3f s wall (x%.1f), %llu messages, %llu dropped\n",
                ClockModeName(executive_.mode()), world_->time(), executive_.wall_s(),
                world_->time() / std::max(executive_.wall_s(), 1e-12),
                static_cast<unsigned long long>(publisher_->published()),
                static_cast<unsigned long long>(publisher_->dropped()));
  o << line;
  std::snprintf(line, sizeof(line), "  %-15s %8s %9s %10s %10s %10s %10s %7s\n", "task", "rate_hz", "ticks", "err_mean",
                "err_p99", "err_max", "exec_max", "missed");
  o << line;
  for (int i = 0; i < executive_.num_tasks(); ++i) {
    const PeriodStats& st = executive_.task_stats(i);
    std::snprintf(line, sizeof(line), "  %-15s %8.1f %9lld %8.4fms %8.4fms %8.4fms %8.4fms %7lld\n",
                  executive_.task_name(i).c_str(), executive_.task_rate_hz(i), static_cast<long long>(st.ticks()),
                  st.lateness_mean_ms(), st.lateness_quantile_ms(0.99), st.lateness_max_ms(), st.exec_max_ms(),
                  static_cast<long long>(st.missed()));
    o << line;
  }
  return o.str();
}

}  // namespace ttbot::rt
