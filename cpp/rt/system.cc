#include "rt/system.h"

#include <chrono>
#include <cmath>
#include <cstdio>
#include <sstream>
#include <thread>

#include <nlohmann/json.hpp>

#include "common/yaml_archive.h"
#include "perception/calibration_io.h"
#include "prediction/gp_target_predictor.h"
#include "planning/configured_parts.h"
#include "rt/policy_kind.h"
#include "rt/scheduling.h"
#include "rt/striking_kind.h"
#include "rt/sim_messages.h"
#include "sim/imaging/miscalibration.h"
#include "wire/auth_key.h"
#include "wire/channels.h"
#include "wire/gp_model_message.h"
#include "wire/policy_model_message.h"
#include "wire/robot_messages.h"

namespace ttbot::rt {
namespace {

// The target predictor at start: the model file of perception.target_model, or none.
std::unique_ptr<prediction::TargetPredictor> StartTargetPredictor(const std::string& path) {
  if (path.empty()) return std::make_unique<prediction::NoTargetPredictor>();  // until a model arrives
  prediction::GpTargetModel model;
  std::string reason;
  if (!wire::LoadGpModelFile(path, &model, &reason)) throw common::ConfigError("perception.target_model: " + reason);
  try {
    return std::make_unique<prediction::GpTargetPredictor>(model);
  } catch (const std::invalid_argument& e) {
    throw common::ConfigError("perception.target_model: " + path + ": " + e.what());
  }
}

// The preparation policy at start: the one strike.policy names; a learned one from the model file
// of strike.policy_model.
std::unique_ptr<decision::PreparationPolicy> StartPolicy(const planning::StrikeConfig& c, uint64_t seed) {
  if (c.policy != planning::PolicyKind::kLearned) {
    if (!c.policy_model.empty())
      throw common::ConfigError("strike.policy_model: set, but strike.policy is not learned (it would be unused)");
    return planning::MakeConfiguredPolicy(c);
  }
  if (c.policy_model.empty())
    throw common::ConfigError("strike.policy_model: strike.policy learned needs a policy_model_t file");
  decision::LspiPolicyModel model;
  std::string reason;
  if (!wire::LoadPolicyModelFile(c.policy_model, &model, &reason))
    throw common::ConfigError("strike.policy_model: " + reason);
  try {
    return planning::MakeConfiguredPolicy(c, &model, PolicySeed(seed, model.version));
  } catch (const std::invalid_argument& e) {
    throw common::ConfigError("strike.policy_model: " + c.policy_model + ": " + e.what());
  }
}

}  // namespace

System::System(const SystemConfig& config, const RunOptions& options)
    : config_(config),
      options_(options),
      executive_(config.executive.clock, static_cast<int64_t>(config.executive.spin_us * 1e3)) {
  const double dt = 1.0 / config_.executive.physics_hz;
  if (config_.executive.phase_us >= 0)
    executive_.SetPhase(std::llround(1e9 / config_.executive.control_hz), std::llround(config_.executive.phase_us * 1e3));
  world_ = std::make_unique<sim::World>(config_.world, dt, static_cast<uint64_t>(config_.executive.seed));
  if (options_.listen && !options_.publish)
    throw std::invalid_argument("System: RunOptions::listen needs publish (the listeners share its LCM)");
  if (config_.executive.serve_hold && config_.executive.clock != ClockMode::kFast)
    throw common::ConfigError("executive.serve_hold: only with clock fast (a realtime world cannot wait)");
  if (config_.executive.serve_hold && !options_.listen)
    throw common::ConfigError("executive.serve_hold: the run does not listen for models (nothing could answer)");
  if (config_.executive.result_hold && config_.executive.clock != ClockMode::kFast)
    throw common::ConfigError("executive.result_hold: only with clock fast (a realtime world cannot wait)");
  if (config_.executive.result_hold && !options_.listen)
    throw common::ConfigError("executive.result_hold: the run does not listen for models (nothing could answer)");
  if (options_.publish || !options_.log_path.empty())
    publisher_ = std::make_unique<wire::Publisher>(config_.lcm.url, options_.log_path, config_.lcm.queue_capacity);
  else
    publisher_ = std::make_unique<wire::Publisher>(wire::Publisher::DiscardAll{});
  // Who may command the robot (wire/message_auth.h): checked on the listeners' threads.
  wire::AuthPolicy auth;
  if (options_.listen) {
    const auto start = std::chrono::system_clock::now().time_since_epoch();
    auth = wire::InboundAuthPolicy(config_.security,
                                   static_cast<uint64_t>(std::chrono::duration_cast<std::chrono::nanoseconds>(start).count()));
    commands_ = std::make_unique<wire::CommandListener>(publisher_->lcm(), auth);
  }
  judge_ = std::make_unique<sim::StrokeJudge>(config_.world.table, config_.reward, config_.world.ball.nominal.radius);
  if (config_.world.opponent.enabled) {
    referee_ = std::make_unique<sim::RallyReferee>(config_.world, config_.strike.prediction, config_.strike.hitting,
                                                   static_cast<uint64_t>(config_.executive.seed));
    opponent_stroke_msg_.player = rally_msg_.player = referee_->profile().name;
    opponent_stroke_msg_.player.reserve(64);
    rally_msg_.player.reserve(64);
  }
  MakePorts();
  robot::RobotPorts ports;
  ports.clock = clock_.get();
  ports.arm = arm_.get();
  ports.ball_cameras = ball_cameras_.get();
  if (!ball_cameras_) ports.ball_state = sensing_.get();
  ports.opponent_cameras = opponent_cameras_.get();
  if (!opponent_cameras_) ports.racket_pose = sensing_.get();
  if (config_.strike.policy == planning::PolicyKind::kOracle) ports.truth = truth_.get();  // evaluation only
  // The robot's parts that the config names, injected: the robot never builds them itself.
  robot::RobotParts parts;
  parts.policy = StartPolicy(config_.strike, static_cast<uint64_t>(config_.executive.seed));
  // The learned selector's draws get their own stream of the run's seed.
  parts.selector = StartSelector(config_.strike, static_cast<uint64_t>(config_.executive.seed));
  parts.target_predictor = StartTargetPredictor(config_.perception.target_model);
  robot_ = std::make_unique<robot::Robot>(MakeRobotConfig(), ports, std::move(parts), publisher_.get());
  // Models pushed over LCM, on their own thread, swapped in by the robot's racket tick.
  if (options_.listen)
    models_ = std::make_unique<LiveModels>(config_.lcm.url, config_.world.cameras.opponent_cameras,
                                           robot_->racket_tracking(), publisher_.get(),
                                           static_cast<uint64_t>(config_.executive.seed), auth);
  robot_->set_model_updates(models_.get());

  const auto& e = config_.executive;
  // Control is added first: at equal releases, and of releases already past, it runs first
  // (rt/executive.h). Only its releases are waited for with the busy wait (executive.spin_us):
  // the others sleep to their release, so the loop's thread spins no more than a bare control
  // loop does (on a virtual machine a spinning vCPU is the one the host preempts).
  executive_.AddTask("control", e.control_hz, [this](const Tick& t) { Control(t); }, /*catch_up=*/false, /*spin=*/true,
                     /*own_thread=*/e.control_thread);
  executive_.AddTask("ball_cameras", e.ball_camera_hz, [this](const Tick& t) { BallCameras(t); }, /*catch_up=*/false,
                     /*spin=*/false);
  executive_.AddTask("racket_cameras", e.racket_camera_hz, [this](const Tick& t) { RacketCameras(t); },
                     /*catch_up=*/false, /*spin=*/false);
  executive_.AddTask("stats", e.stats_hz, [this](const Tick& t) { Stats(t); }, /*catch_up=*/false, /*spin=*/false);
  // Physics catches up after a stall, so simulated time stays locked to the wall clock.
  executive_.AddTask("physics", e.physics_hz, [this](const Tick& t) { Physics(t); }, /*catch_up=*/true,
                     /*spin=*/false);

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
  if (models_)
    models_->SizeInputs(&loop_stats_);  // TT_CONTROL, then every model channel
  else
    loop_stats_.n_inputs = 0;  // no listeners: no inputs
}

void System::MakePorts() {
  const auto& p = config_.perception;
  const auto& rig = config_.world.cameras.ball_cameras;
  const uint64_t seed = static_cast<uint64_t>(config_.executive.seed);
  clock_ = std::make_unique<SimClock>(world_.get());
  arm_ = std::make_unique<SimArm>(world_.get());
  truth_ = std::make_unique<SimTruth>(world_.get());
  sensing_ = std::make_unique<SimSensing>(world_.get(), referee_.get(), config_.sensing, seed ^ 0x5e45ull);
  const auto& faults = config_.faults;
  faults.CheckAgainstRig(static_cast<int>(rig.size()), static_cast<int>(config_.world.cameras.opponent_cameras.size()));
  if (p.ball_source == BallSource::kProjected)
    ball_cameras_ =
        std::make_unique<SimProjectedBallCameras>(world_.get(), rig, p, config_.world.ball.nominal.radius, seed, faults);
  else if (p.ball_source == BallSource::kImages)
    ball_cameras_ = std::make_unique<SimBallCameraImages>(world_.get(), rig, p, config_.world, seed, faults);
  if (p.racket.source != RacketSource::kTruthPlusNoise)
    opponent_cameras_ = std::make_unique<SimOpponentCameras>(world_.get(), config_.world.cameras.opponent_cameras,
                                                             p.racket, config_.world, seed * 104729u + 3u, faults);
}

robot::RobotConfig System::MakeRobotConfig() const {
  robot::RobotConfig r;
  const auto& w = config_.world;
  // The robot's knowledge of the world is the shared models, read from the same config sections.
  r.table = w.table;
  r.racket = w.racket;
  r.wam = w.wam;
  r.ball_radius = w.ball.nominal.radius;
  r.control_dt = 1.0 / config_.executive.physics_hz;
  r.control_period = 1.0 / config_.executive.control_hz;
  r.safety = config_.safety;
  r.controller = config_.controller;
  r.strike = config_.strike;
  r.reward = config_.reward;
  r.ball = config_.perception.ball;
  r.racket_tracking = RobotPart(config_.perception.racket);
  r.swing = config_.perception.swing;
  // Perception sees the cameras through their calibrations.
  try {
    r.ball_cameras = perception::ReadRigCalibrations(config_.perception.calibration_dir, w.cameras.ball_cameras);
    r.opponent_cameras = perception::ReadRigCalibrations(config_.perception.calibration_dir, w.cameras.opponent_cameras);
  } catch (const std::exception& e) {  // a missing or unreadable calibration is the config's error
    throw common::ConfigError(std::string("perception.calibration_dir: ") + e.what());
  }
  // The world's miscalibration fault: what perception believes of a bumped camera (faults.*).
  const auto& f = config_.faults;
  if (f.miscalibrated_ball_camera >= 0 && f.miscalibrated_ball_camera < static_cast<int>(r.ball_cameras.size()))
    r.ball_cameras[f.miscalibrated_ball_camera] =
        sim::Miscalibrate(r.ball_cameras[f.miscalibrated_ball_camera], f.miscalibration_offset_m, f.miscalibration_rotation_deg);
  r.seed = static_cast<uint64_t>(config_.executive.seed);
  return r;
}

System::~System() {
  models_.reset();    // stop the model listener while the perception it built for exists
  robot_.reset();     // its camera threads read the ports
  commands_.reset();  // stop the listener before the publisher destroys the LCM instance
  publisher_.reset();
}

void System::OperatorReset() {
  const double wait = config_.executive.operator_reset_s;
  const control::SafetySupervisor& sup = robot_->supervisor();
  if (wait < 0 || !sup.faulted() || !sup.at_rest()) {
    rest_since_ = -1.0;
    return;
  }
  const double now = world_->time();
  if (rest_since_ < 0) rest_since_ = now;
  if (now - rest_since_ >= wait && robot_->Reset()) {
    std::fprintf(stderr, "[ttbot-rt] %.3f s: safety fault %s reset by the simulated operator (%.1f s at rest)\n", now,
                 control::SafetyFaultName(sup.fault().fault), now - rest_since_);
    rest_since_ = -1.0;
  }
}

void System::Run(const std::atomic<bool>* stop) {
  const auto& e = config_.executive;
  // A pinned loop gets its CPU to itself: the cameras' rendering and vision, the publisher and the
  // listeners (all started by now) run on the others. With its own thread the control task is what
  // gets the CPU, and the rest of the loop runs beside those threads.
  const bool control_apart = e.control_thread && e.clock == ClockMode::kRealtime;
  ApplySchedulingPolicy("ttbot-rt", e.lock_memory, e.rt_priority, control_apart ? -1 : e.cpu);
  if (control_apart) {
    executive_.SetOwnThreadStart([&e] {
      ApplySchedulingPolicy("ttbot-rt control", false, e.rt_priority > 0 ? e.rt_priority + 1 : 0, e.cpu);
      if (e.cpu >= 0) MoveOtherThreadsOff("ttbot-rt", e.cpu);
    });
  } else if (e.cpu >= 0) {
    MoveOtherThreadsOff("ttbot-rt", e.cpu);
  }
  run_wall_start_ns_ = MonotonicNowNs();
  last_status_wall_ns_ = run_wall_start_ns_;
  std::atomic<bool> stop_now{false};
  executive_.Run(config_.executive.duration_s, &stop_now, [&] {
    if ((stop && stop->load()) || (commands_ && commands_->shutdown_requested()) || episode_done_) stop_now.store(true);
    for (int n = commands_ ? commands_->TakeServeRequests() : 0; n > 0; --n) world_->ServeNow();
    if (commands_ && commands_->TakeResetRequests() > 0 && !robot_->Reset())
      std::fprintf(stderr, "[ttbot-rt] RESET refused: the arm is not at rest yet (send it again)\n");
    OperatorReset();
    // Rallies: the opponent plays, the launcher rests; an episode brings its own ball.
    world_->set_serving((!commands_ || commands_->running()) && !referee_ && !episode_on_);
    if (lockstep()) publisher_->WaitBelow(publisher_->capacity() / 2);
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
  if (episode_on_) {
    episode_result_.end_t = world_->time();
    episode_result_.max_torque_ratio = robot_->max_abs_torque_ratio();
  }
}

void System::SetEpisode(const OutcomeEpisode& e) {
  if (referee_) throw std::invalid_argument("System::SetEpisode: an outcome episode needs world.opponent.enabled false");
  if (!(e.ball_t >= 0.0) || (e.move && !(e.move_t >= 0.0)))
    throw std::invalid_argument("System::SetEpisode: ball_t and move_t must be >= 0 (times of the run)");
  if (e.move && e.pose == decision::PreparationPose::kNone) throw std::invalid_argument("System::SetEpisode: no pose");
  if (!e.ball.pos.allFinite() || !e.ball.vel.allFinite() || !e.ball.spin.allFinite())
    throw std::invalid_argument("System::SetEpisode: the ball state is not finite");
  episode_on_ = true;
  episode_ = e;
  episode_result_ = OutcomeEpisodeResult{};
  world_->set_serving(false);
  world_->set_robot_racket_solid(e.robot_racket_solid);
  if (e.move) robot_->SchedulePreparation(e.pose, e.move_t);
}

void System::EpisodeBeforeStep() {
  // The ball enters at the step that starts at ball_t (the recording's state is the end of a step).
  if (episode_ball_in_ || world_->time() < episode_.ball_t - 0.5 * world_->dt()) return;
  world_->SetBall(episode_.ball, episode_.coefficients);
  episode_ball_in_ = true;
  episode_flight_ = world_->flight_id();
}

void System::EpisodeAfterStep(const models::BallState& before) {
  if (!episode_ball_in_ || episode_result_.crossed || world_->flight_id() != episode_flight_) return;
  const models::BallState& now = world_->ball().state;
  double a = 0.0;
  if (!sim::CrossesPlane(before, now, config_.strike.prediction.hitting_plane_x, &a)) return;
  episode_result_.crossed = true;
  episode_result_.cross_t = world_->time() - (1.0 - a) * world_->dt();
  episode_result_.cross_pos = before.pos + a * (now.pos - before.pos);
  if (!episode_.robot_racket_solid) episode_done_ = true;  // the replay check ends at its crossing
}

void System::Control(const Tick&) {
  robot_->Control();
  const sim::RacketState& r = world_->robot_racket();
  if (judge_open_) {
    const sim::BallTruth& b = world_->ball();
    judge_->AddSample(world_->time(), b.state.pos, b.state.vel, r.center, r.velocity);
  }
  publisher_->Publish(wire::kRobotRacket,
                      TrueRacketPose(r, ttbot_msgs::racket_pose_t::OWNER_ROBOT, world_->time()));
}

void System::BallCameras(const Tick&) {
  FillBallTruth(world_->time(), world_->ball(), &truth_msg_);
  publisher_->Publish(wire::kBallTruth, truth_msg_);
  const bool planned = robot_->BallCameras(lockstep());
  // The robot's flight id of the ball being judged: the first incoming ball the robot perceived
  // after this one started (the join of TT_STROKE_RESULT with the robot's messages).
  const robot::IncomingBall& in = robot_->incoming();
  if (judge_open_ && judged_robot_flight_ == 0 && in.open() && in.flight_start_t() >= judge_open_t_)
    judged_robot_flight_ = in.flight_id();
  if (!planned) return;
  const planning::StrikePlan& plan = robot_->planner().plan();
  if (judge_open_ && plan.flight_id == judged_robot_flight_) judge_->SetStrikeTime(plan.hit_time);
}

void System::RacketCameras(const Tick&) {
  publisher_->Publish(wire::kOpponentRacketTruth, TrueRacketPose(world_->opponent_racket(),
                                                                 ttbot_msgs::racket_pose_t::OWNER_OPPONENT, world_->time()));
  robot_->RacketCameras(lockstep());
}

int System::IncomingBall() const { return referee_ ? referee_->incoming_id() : world_->ball().flight_id; }
void System::Physics(const Tick&) {
  if (referee_) referee_->BeforeStep(world_.get());
  if (episode_on_) EpisodeBeforeStep();
  if (config_.executive.serve_hold && world_->serve_due_next_step()) HoldServe();
  const models::BallState ball_before = world_->ball().state;
  world_->Step();
  if (episode_on_) EpisodeAfterStep(ball_before);
  if (referee_) {
    referee_->AfterStep(*world_, strokes_.returned);
    PublishOpponent();
  }
  JudgeStep();
  if (episode_on_ && judge_open_ && EpisodeVerdictSettled()) EpisodeFlyAlone();
}

namespace {

// A held step's wait (executive.serve_hold, result_hold): until accepted() exceeds `before`,
// swapping in what has arrived meanwhile (swap() true: a model went in), at most timeout_s of wall
// time. False when it timed out.
template <class Accepted, class Swap>
bool WaitForAnswer(double timeout_s, int64_t before, Accepted accepted, Swap swap) {
  const int64_t deadline = MonotonicNowNs() + static_cast<int64_t>(timeout_s * 1e9);
  while (accepted() <= before) {
    if (swap()) continue;
    if (MonotonicNowNs() > deadline) return false;
    std::this_thread::sleep_for(std::chrono::microseconds(200));
  }
  return true;
}

}  // namespace

void System::HoldServe() {
  const bool answered = WaitForAnswer(
      config_.executive.serve_hold_timeout_s, striking_accepted_at_judge_, [&] { return models_->striking_accepted(); },
      [&] { return models_->SwapSelector(robot_->selector_slot(), wire::ToUtime(world_->time()), publisher_.get()); });
  if (!answered)
    std::fprintf(stderr,
                 "ttbot-rt: the serve at t = %.3f s waited %.0f s for a striking database pushed after the last "
                 "stroke (%lld accepted before it, %lld refused in all); serving\n",
                 world_->time(), config_.executive.serve_hold_timeout_s,
                 static_cast<long long>(striking_accepted_at_judge_),
                 static_cast<long long>(models_->striking_refused()));
}

void System::HoldResult() {
  const int64_t before = models_->policy_accepted();
  const bool answered = WaitForAnswer(
      config_.executive.serve_hold_timeout_s, before, [&] { return models_->policy_accepted(); },
      [&] { return models_->SwapPolicy(robot_->policy_slot(), wire::ToUtime(world_->time()), publisher_.get()); });
  if (!answered)
    std::fprintf(stderr,
                 "ttbot-rt: the stroke result at t = %.3f s waited %.0f s for a policy pushed after it (%lld "
                 "accepted before, %lld refused in all); playing on\n",
                 world_->time(), config_.executive.serve_hold_timeout_s, static_cast<long long>(before),
                 static_cast<long long>(models_->policy_refused()));
}

void System::JudgeStep() {
  const sim::BallTruth& b = world_->ball();
  const int incoming = IncomingBall();
  if (incoming != judged_flight_) {
    if (judge_open_) FinishStroke();
    judged_flight_ = incoming;
    judge_->Reset();
    // Each ball that comes towards the robot is judged once (a rally's feed goes to the opponent).
    judge_open_ = b.in_play && b.state.vel.x() < 0.0;
    judge_open_t_ = world_->time();
    judged_robot_flight_ = 0;
    for (int k = 0; k < 6; ++k) contacts_seen_[k] = world_->contacts(static_cast<sim::Contact>(k));
    return;
  }
  if (!judge_open_) return;
  for (int k = 1; k < 6; ++k) {
    const auto kind = static_cast<sim::Contact>(k);
    const int64_t n = world_->contacts(kind);
    if (n == contacts_seen_[k]) continue;
    contacts_seen_[k] = n;
    judge_->OnContact(world_->time(), kind, b.state.pos);
    // A stroke is decided once the returned ball lands (the rest of its flight cannot change it).
    if (kind == sim::Contact::kTable && judge_->Finish().landed) {
      FinishStroke();
      return;
    }
  }
  if (!b.in_play) FinishStroke();
}

bool System::EpisodeVerdictSettled() const {
  // Nothing the robot does any more can change the verdict on the episode's ball: after a hit,
  // once the reward window is over and the ball flies away from the robot; without one, once the
  // ball is well past the hitting plane (out of the racket's reach) and past the window around
  // its closest approach. (The judge's classification needs only the ball after that.)
  if (!episode_.fly_alone || !episode_.robot_racket_solid || !episode_ball_in_ || judged_flight_ != episode_flight_)
    return false;
  constexpr double kMargin = 0.01;       // [s] past the reward window
  constexpr double kPassedPlane = 0.5;   // [m] beyond the hitting plane, away from the table
  const models::BallState& b = world_->ball().state;
  const double t = world_->time(), settled = judge_->reward_time() + config_.reward.Horizon() + kMargin;
  if (judge_->hit()) return b.vel.x() > 0.0 && t >= settled;
  return b.vel.x() < 0.0 && b.pos.x() < config_.strike.prediction.hitting_plane_x - kPassedPlane && t >= settled;
}

void System::EpisodeFlyAlone() {
  // The rest of the flight, the ball alone, in this one tick: the judge gets its samples at the
  // control ticks' times, with the robot's racket held where it is (it cannot reach the ball any
  // more, and samples after the reward window only feed min_distance and the net crossing).
  const sim::RacketState racket = world_->robot_racket();
  const Eigen::Vector3d still = Eigen::Vector3d::Zero();
  const double dt = world_->dt(), control_hz = config_.executive.control_hz;
  const double end = config_.executive.duration_s;
  int64_t next_tick = static_cast<int64_t>(std::ceil(world_->time() * control_hz - 1e-9));
  while (judge_open_ && world_->time() < end - 0.5 * dt) {
    const double t = world_->time();
    if (next_tick / control_hz <= t + 1e-9) {
      const sim::BallTruth& b = world_->ball();
      judge_->AddSample(t, b.state.pos, b.state.vel, racket.center, still);
      next_tick = static_cast<int64_t>(std::floor(t * control_hz + 1e-9)) + 1;
    }
    const models::BallState before = world_->ball().state;
    world_->StepBallAlone();
    EpisodeAfterStep(before);
    JudgeStep();
  }
  episode_done_ = true;
}

void System::PublishOpponent() {
  sim::StrokeRecord r;
  while (referee_->TakeStroke(&r)) {
    FillOpponentStroke(world_->time(), r, &opponent_stroke_msg_);
    publisher_->Publish(wire::kOpponentStroke, opponent_stroke_msg_);
  }
  sim::RallyRecord rally;
  while (referee_->TakeRally(&rally)) {
    FillRally(world_->time(), rally, referee_->opponent().player_index(), &rally_msg_);
    publisher_->Publish(wire::kRally, rally_msg_);
    ++rallies_.rallies;
    rallies_.opponent_strokes += rally.opponent_strokes;
    rallies_.robot_returns += rally.robot_returns;
    ++rallies_.ended_by[rally.ended_by];
  }
}

void System::FinishStroke() {
  judge_open_ = false;
  const sim::StrokeOutcome o = judge_->Finish();
  const robot::OwnStrokeRewardResult own = robot_->own_reward(judged_robot_flight_);
  ttbot_msgs::stroke_result_t& m = result_msg_;
  FillStrokeResult(world_->time(), o, own, &m);
  m.flight_id = judged_robot_flight_;
  m.truth_flight_id = judged_flight_;
  publisher_->Publish(wire::kStrokeResult, m);
  if (models_) striking_accepted_at_judge_ = models_->striking_accepted();  // a held serve waits for a newer one
  if (config_.executive.result_hold) HoldResult();

  StrokeTotals& s = strokes_;
  ++s.judged;
  s.hit += o.hit;
  s.over_net += o.over_net;
  s.returned += o.returned;
  s.refused += robot_->planner().refused();  // the planner still follows the ball being judged
  s.reward_sum += own.value.reward;
  if (o.returned) {
    const auto& target = config_.strike.hitting.target;
    s.landing_error_sum += (o.landing - Eigen::Vector2d(target[0], target[1])).norm();
  }
  if (std::isfinite(o.min_distance)) s.min_distance_sum += o.min_distance;

  // The outcome hook: the world's verdict (on hardware the robot's own judge will supply it) and the
  // reward from the robot's own data.
  prediction::StrokeOutcomeReport report;
  report.flight_id = judged_robot_flight_;
  report.hit = o.hit;
  report.over_net = o.over_net;
  report.returned = o.returned;
  report.reward = own.value.reward;
  report.reward_pos = own.value.reward_pos;
  report.reward_vel = own.value.reward_vel;
  report.landing = o.landing;
  robot_->OnStrokeOutcome(report);
  if (episode_on_ && episode_ball_in_ && judged_flight_ == episode_flight_) {
    episode_result_.judged = true;
    episode_result_.outcome = o;
    episode_result_.refused = robot_->planner().refused();
    if (episode_.robot_racket_solid) episode_done_ = true;
  }
}

void System::FillLoopStats(ttbot_msgs::loop_stats_t* msg) const {
  msg->utime = wire::ToUtime(world_->time());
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
  if (models_) models_->FillInputs(commands_->stats(), msg);
}

void System::Stats(const Tick&) {
  FillLoopStats(&loop_stats_);
  publisher_->Publish(wire::kLoopStats, loop_stats_);
}

std::string System::SummaryJson() const {
  using nlohmann::ordered_json;
  const double wall = executive_.wall_s();
  const StrokeTotals& st = strokes_;
  const double n = std::max<double>(st.judged, 1);
  const RallyTotals& ra = rallies_;
  ordered_json j;
  j["clock"] = ClockModeName(executive_.mode());
  j["seed"] = config_.executive.seed;
  j["sim_time_s"] = world_->time();
  j["wall_time_s"] = wall;
  j["realtime_factor"] = world_->time() / std::max(wall, 1e-12);
  j["messages"] = {{"published", publisher_->published()}, {"dropped", publisher_->dropped()}};
  j["world"] = {{"flights", world_->flight_id()}, {"max_torque_ratio", robot_->max_abs_torque_ratio()}};
  const control::SafetySupervisor& sup = robot_->supervisor();
  j["safety"] = {{"faults", sup.faults()},
                 {"last_fault", control::SafetyFaultName(sup.fault().fault)},
                 {"faulted_at_end", sup.faulted()}};
  j["strokes"] = {{"judged", st.judged},
                  {"hit", st.hit},
                  {"over_net", st.over_net},
                  {"returned", st.returned},
                  {"refused", st.refused},
                  {"success_rate", st.returned / n},
                  {"hit_rate", st.hit / n},
                  {"mean_reward", st.reward_sum / n},
                  {"landing_error_mean_m", st.returned ? st.landing_error_sum / st.returned : 0.0},
                  {"min_distance_mean_m", st.min_distance_sum / n}};
  j["rallies"] = {{"count", ra.rallies},
                  {"opponent_strokes", ra.opponent_strokes},
                  {"robot_returns", ra.robot_returns},
                  {"ended_by",
                   {{"robot_miss", ra.ended_by[0]},
                    {"opponent_miss", ra.ended_by[1]},
                    {"opponent_out", ra.ended_by[2]},
                    {"timeout", ra.ended_by[3]}}}};
  ordered_json tasks = ordered_json::object();
  for (int i = 0; i < executive_.num_tasks(); ++i) {
    const PeriodStats& ps = executive_.task_stats(i);
    tasks[executive_.task_name(i)] = {{"rate_hz", executive_.task_rate_hz(i)},
                                      {"ticks", ps.ticks()},
                                      {"period_error_mean_ms", ps.lateness_mean_ms()},
                                      {"period_error_p99_ms", ps.lateness_quantile_ms(0.99)},
                                      {"period_error_max_ms", ps.lateness_max_ms()},
                                      {"exec_time_mean_ms", ps.exec_mean_ms()},
                                      {"exec_time_max_ms", ps.exec_max_ms()},
                                      {"missed", ps.missed()}};
    if (executive_.mode() == ClockMode::kRealtime) {  // when, for a comparison in time (period_stats.h)
      ordered_json events = ordered_json::array();
      ordered_json causes = ordered_json::array();  // beside each event: what stood before the tick
      for (const auto& e : ps.miss_events()) {
        events.push_back({e.monotonic_ns * 1e-9, e.count});
        causes.push_back({{"lateness_ms", e.cause.lateness_ns * 1e-6},
                          {"queued_ms", e.cause.queued_ns * 1e-6},
                          {"after", e.cause.after_task >= 0 ? executive_.task_name(e.cause.after_task) : ""}});
      }
      tasks[executive_.task_name(i)]["missed_events_monotonic_s"] = events;
      tasks[executive_.task_name(i)]["missed_events_cause"] = causes;
    }
  }
  j["tasks"] = tasks;
  return j.dump(2) + "\n";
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
