// ttbot-bench: latency and throughput of every stage of the realtime core, of the whole loop on
// the fast clock, and of the machine's own timer (the floor under every realtime figure).
//
//   ttbot-bench [--only NAME[,NAME]] [--seconds S] [--sim-seconds N] [--spin-us US]
//               [--json PATH] [--list]
//
// Method of the micro-benchmarks (everything but system_fast and timer_*):
//   warm-up   max(0.05, S/10) s of calls, each timed; their median m decides the timing unit
//   unit      m >= 1 us: one call, timed alone with CLOCK_MONOTONIC (the figure includes one
//             clock read, see clock_read); m < 1 us: a batch of B ≈ 10 us / m back-to-back
//             calls, timed as one and divided by B, so the clock's cost stays below ~1 %. The
//             quantiles of batched benchmarks are those of batch means (they hide single-call
//             outliers); the table's "timing" column says which.
//   measured  S s of units; optional untimed preparation (a reset, the controller's torques,
//             the publisher's back-pressure) runs between units.
//   figures   mean / p50 / p99 / max per call [us]; throughput = calls / (wall time of the
//             measured phase − preparation time) [calls/s], measured independently of the
//             per-unit times (it also pays the loop's and the clock's overhead).
// system_fast runs rt::System (ttbot-rt's loop) on the fast clock for N simulated seconds;
// timer_sleep / timer_sleep_spin wait for a 500 Hz release with rt::ExecutiveClock (the
// executive's own wait: clock_nanosleep(TIMER_ABSTIME), optionally followed by a busy wait of
// --spin-us, as in rt/clock.h) for S s each and report the lateness of every wake-up.
//
// Exit codes: 0 success, 2 bad command line, 1 runtime failure.

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <sstream>
#include <stdexcept>
#include <string>
#include <thread>
#include <type_traits>
#include <vector>

#include <ttbot_msgs/loop_stats_t.hpp>
#include <ttbot_msgs/robot_state_t.hpp>

#include "app/bench_auth.h"
#include "app/bench_gp.h"
#include "app/bench_policy.h"
#include "app/bench_striking.h"
#include "app/bench_measure.h"
#include "app/bench_perception.h"
#include "app/bench_planning.h"
#include "app/bench_racket.h"
#include "app/bench_racket3d.h"
#include "common/atomic_file.h"
#include "control/inverse_dynamics_controller.h"
#include "kinematics/wam_dh.h"
#include "rt/clock.h"
#include "rt/system.h"
#include "sim/world/ball_simulator.h"
#include "sim/world/scene_mjcf.h"
#include "sim/world/world.h"
#include "wire/publisher.h"

namespace {

using ttbot::rt::MonotonicNowNs;
using namespace ttbot::bench;
namespace kin = ttbot::kinematics;
namespace models = ttbot::models;
namespace sim = ttbot::sim;
namespace rt = ttbot::rt;

// --- the stages -------------------------------------------------------------------------------

Result BenchClockRead(double s) {
  return Measure("clock_read", s, [] { DoNotOptimize(MonotonicNowNs()); });
}

/// The two rackets World passes to every ball step, both standing still.
struct IdleRackets {
  sim::RacketMotion m[2];
  IdleRackets() {
    const sim::WorldConfig c;
    const Eigen::Vector3d robot(-1.6, -0.3, 1.0), opponent(c.opponent_racket.idle_position.data());
    m[0].center0 = m[0].center1 = robot;
    m[0].orient0 = m[0].orient1 = Eigen::Quaterniond(Eigen::AngleAxisd(M_PI / 2, Eigen::Vector3d::UnitY()));
    m[1].center0 = m[1].center1 = opponent;
    m[1].orient0 = m[1].orient1 = Eigen::Quaterniond(Eigen::AngleAxisd(-M_PI / 2, Eigen::Vector3d::UnitY()));
    m[0].id = 0;
    m[1].id = 1;
  }
};

/// Sets the contacts-per-call figure (checks that each setup does what its name says).
void SetContactsPerCall(int64_t contacts, int64_t calls, Result* r) {
  const std::string v = Num(static_cast<double>(contacts) / std::max<int64_t>(calls, 1));
  r->extra_json += (r->extra_json.empty() ? "" : ", ") + std::string("\"contacts_per_call\": ") + v;
  r->note += (r->note.empty() ? "" : ", ") + v + " contacts/call";
}

/// Mid-court, 1 ms steps that touch nothing (the ball is reset to the same spot before each unit).
Result BenchBallFreeFlight(double s) {
  sim::BallSimulator sim(models::TableConfig{}, models::RacketGeometry{});
  IdleRackets rackets;
  models::BallState s0;
  s0.pos = {0.6, -0.1, 1.1};
  s0.vel = {-5.5, -0.3, 0.5};
  s0.spin = {0.0, -40.0, 0.0};
  int64_t contacts = 0, calls = 0;
  sim::ContactEvent ev[8];
  Result r = Measure(
      "ball_free_flight", s,
      [&] {
        contacts += sim.Step(1e-3, rackets.m, 2, ev, 8);
        ++calls;
      },
      [&] { sim.Reset(s0); }, 64);  // 64 steps: 0.35 m of flight, still over the table
  SetContactsPerCall(contacts, calls, &r);
  return r;
}

/// A 1 ms step in which the ball hits the table (the call includes a 72-byte state reset).
Result BenchBallTableBounce(double s) {
  const models::TableConfig table;
  sim::BallSimulator sim(table, models::RacketGeometry{});
  IdleRackets rackets;
  models::BallState s0;
  s0.pos = {-0.5, 0.1, table.height + 0.020 + 0.002};  // 2 mm above: impact mid-step
  s0.vel = {-5.0, -0.2, -4.0};
  s0.spin = {0.0, -40.0, 5.0};
  int64_t contacts = 0, calls = 0;
  sim::ContactEvent ev[8];
  Result r = Measure("ball_table_bounce", s, [&] {
    sim.Reset(s0);
    contacts += sim.Step(1e-3, rackets.m, 2, ev, 8);
    ++calls;
  });
  SetContactsPerCall(contacts, calls, &r);
  return r;
}

/// A 1 ms step in which a swinging racket (translating and turning) hits the ball.
Result BenchBallRacketHit(double s) {
  const models::RacketGeometry geometry;
  sim::BallSimulator sim(models::TableConfig{}, geometry);
  IdleRackets rackets;
  models::BallState s0;
  s0.pos = {-1.6, -0.3, 1.0};
  s0.vel = {-6.0, 0.2, -0.5};
  s0.spin = {0.0, -40.0, 0.0};
  sim::RacketMotion& m = rackets.m[0];
  const double dt = 1e-3, gap = 0.004;  // blade face to ball surface at t = 0: impact mid-step
  m.velocity = {5.0, 0.0, 1.0};
  m.angular_velocity = {0.0, 0.0, 10.0};
  m.center0 = s0.pos - Eigen::Vector3d(0.020 + geometry.half_thickness + gap, 0, 0);
  m.center1 = m.center0 + dt * m.velocity;
  m.orient1 = Eigen::Quaterniond(Eigen::AngleAxisd(dt * m.angular_velocity.z(), Eigen::Vector3d::UnitZ())) * m.orient0;
  int64_t contacts = 0, calls = 0;
  sim::ContactEvent ev[8];
  Result r = Measure("ball_racket_hit", s, [&] {
    sim.Reset(s0);
    contacts += sim.Step(dt, rackets.m, 2, ev, 8);
    ++calls;
  });
  SetContactsPerCall(contacts, calls, &r);
  return r;
}

/// Joint states around the awaiting pose, cycled through so that no call repeats the last.
std::vector<kin::JointVector> JointStates(const kin::JointVector& centre, double spread, int n) {
  std::vector<kin::JointVector> v;
  for (int i = 0; i < n; ++i) {
    kin::JointVector d;
    for (int j = 0; j < kin::kWamDof; ++j) d[j] = spread * std::sin(1.7 * i + 0.9 * j);
    v.push_back(centre + d);
  }
  return v;
}

Result BenchWamFk(double s) {
  const models::WamConfig wam;
  const Eigen::Isometry3d base = wam.base(), tool = wam.tool();
  const auto qs = JointStates(wam.awaiting(), 0.2, 16);
  kin::WamFrames frames;
  unsigned i = 0;
  return Measure("wam_fk", s, [&] {
    kin::WamForwardKinematics(qs[i++ & 15], base, tool, &frames);
    DoNotOptimize(frames);
  });
}

/// The Jacobian alone, from frames computed beforehand (q -> J costs wam_fk + this).
Result BenchWamJacobian(double s) {
  const models::WamConfig wam;
  std::vector<kin::WamFrames> frames;
  for (const auto& q : JointStates(wam.awaiting(), 0.2, 16)) frames.push_back(kin::WamForwardKinematics(q, wam.base(), wam.tool()));
  unsigned i = 0;
  return Measure("wam_jacobian", s, [&] {
    const kin::WamJacobianMatrix J = kin::WamToolJacobian(frames[i++ & 15]);
    DoNotOptimize(J);
  });
}

/// On the controller's own arm-only model, as rt::System builds it.
Result BenchController(double s) {
  const sim::WorldConfig c;
  const models::MujocoModel arm(models::BuildArmDynamicsMjcf(c.racket, c.wam, 1e-3), "wam_dynamics.xml");
  ttbot::control::InverseDynamicsController controller(arm.model(), ttbot::control::ControllerConfig{});
  const auto qs = JointStates(c.wam.awaiting(), 0.05, 16), qds = JointStates(kin::JointVector::Zero(), 0.5, 16);
  const kin::JointVector q_des = c.wam.awaiting(), zero = kin::JointVector::Zero();
  unsigned i = 0;
  return Measure("controller", s, [&] {
    const unsigned k = i++ & 15;
    DoNotOptimize(controller.Compute(qs[k], qds[k], q_des, zero, zero).torque);
  });
}

/// mj_step on the controller's arm-only model, held like the world's arm: the floor under
/// world_step_idle (same bodies and joints, none of the scene's geoms, cameras or mocap bodies).
Result BenchArmModelStep(double s) {
  const sim::WorldConfig c;
  const models::MujocoModel arm(models::BuildArmDynamicsMjcf(c.racket, c.wam, 1e-3), "wam_dynamics.xml");
  models::MujocoData d = arm.MakeData();
  ttbot::control::InverseDynamicsController controller(arm.model(), ttbot::control::ControllerConfig{});
  const kin::JointVector q_des = c.wam.awaiting(), zero = kin::JointVector::Zero();
  for (int j = 0; j < kin::kWamDof; ++j) d->qpos[j] = q_des[j];
  int64_t steps = 0;
  return Measure(
      "arm_model_mj_step", s, [&] { mj_step(arm.model(), d.get()); },
      [&] {
        if (steps++ % 2 == 0) {
          const auto& tau = controller.Compute(kin::JointVector(d->qpos), kin::JointVector(d->qvel), q_des, zero, zero).torque;
          for (int j = 0; j < kin::kWamDof; ++j) d->ctrl[j] = tau[j];
        }
      });
}

/// World::Step with the arm held by the controller every second step (500 Hz, untimed), as in
/// rt::System. serve: 0 launcher off (arm only), 1 default launcher, 2 a new serve whenever the
/// ball is out of play (always a ball in flight).
Result BenchWorldStep(const std::string& name, double s, int serve) {
  const sim::WorldConfig c;
  sim::World w(c, 1e-3, 1);
  const models::MujocoModel arm(models::BuildArmDynamicsMjcf(c.racket, c.wam, 1e-3), "wam_dynamics.xml");
  ttbot::control::InverseDynamicsController controller(arm.model(), ttbot::control::ControllerConfig{});
  const kin::JointVector q_des = c.wam.awaiting(), zero = kin::JointVector::Zero();
  w.set_serving(serve > 0);
  if (serve == 2) w.ServeNow();
  int64_t in_play = 0;
  Result r = Measure(
      name, s, [&] { w.Step(); },
      [&] {
        if (serve == 2 && !w.ball().in_play) w.ServeNow();
        in_play += w.ball().in_play;
        if (w.steps() % 2 == 0) w.SetArmTorque(controller.Compute(w.arm().q, w.arm().qd, q_des, zero, zero).torque);
      });
  int64_t contacts = 0;
  for (int k = 1; k <= 5; ++k) contacts += w.contacts(static_cast<sim::Contact>(k));
  const std::string fraction = Num(static_cast<double>(in_play) / std::max<int64_t>(w.steps(), 1));
  r.extra_json = "\"ball_in_play_fraction\": " + fraction + ", \"flights\": " + std::to_string(w.flight_id());
  r.note = "ball in play " + fraction + " of steps";
  SetContactsPerCall(contacts, w.steps(), &r);
  return r;
}

/// Publisher::Publish on memq:// while its own thread drains the ring on the other core; the
/// back-pressure wait (outside the timed units) keeps the ring from overflowing.
template <class Msg>
Result BenchPublish(const std::string& name, double s, Msg msg, const char* channel) {
  const ttbot::rt::LcmConfig lcm;
  ttbot::wire::Publisher pub("memq://", "", lcm.queue_capacity);
  const auto cap = static_cast<uint64_t>(pub.capacity());
  Result r = Measure(
      name, s,
      [&] {
        ++msg.utime;
        pub.Publish(channel, msg);
      },
      [&] {
        if (pub.pending() > cap / 2) pub.WaitBelow(cap / 8);
      },
      pub.capacity() / 4);
  pub.Flush();
  r.extra_json = "\"dropped\": " + std::to_string(pub.dropped()) + ", \"bytes\": " + std::to_string(msg.getEncodedSize());
  r.note = std::to_string(msg.getEncodedSize()) + " bytes, " + std::to_string(pub.dropped()) + " dropped";
  return r;
}

Result BenchPublishRobotState(double s) {
  ttbot_msgs::robot_state_t m{};
  for (int j = 0; j < 7; ++j) m.q[j] = 0.1 * j;
  return BenchPublish("publish_robot_state", s, m, "TT_ROBOT_STATE");
}

Result BenchPublishLoopStats(double s) {
  ttbot_msgs::loop_stats_t m{};
  const char* tasks[] = {"control", "ball_cameras", "racket_cameras", "stats", "physics"};  // as rt::System's
  m.n_tasks = 5;
  m.name.assign(std::begin(tasks), std::end(tasks));
  m.rate_hz = {500, 200, 60, 1, 1000};
  m.ticks.assign(5, 12345);
  m.period_error_mean_ms = m.period_error_p99_ms = m.period_error_max_ms = std::vector<double>(5, 0.01);
  m.exec_time_mean_ms = m.exec_time_max_ms = std::vector<double>(5, 0.002);
  m.missed.assign(5, 0);
  return BenchPublish("publish_loop_stats", s, m, "TT_LOOP_STATS");
}

/// ttbot-rt's loop (rt::System, default config, memq://) on the fast clock. Per-call figures
/// are wall time per physics step (1 ms simulated); PeriodStats keeps no exec-time quantiles.
Result BenchSystemFast(double sim_seconds, std::string* report) {
  ttbot::rt::SystemConfig c;
  c.executive.clock = rt::ClockMode::kFast;
  c.executive.duration_s = sim_seconds;
  c.lcm.url = "memq://";
  ttbot::rt::System sys(c);
  sys.Run(nullptr);
  const auto& e = sys.executive();
  const double wall = e.wall_s(), sim = sys.world().time();
  const int64_t steps = sys.world().steps();
  Result r;
  r.name = "system_fast";
  r.unit = "us per physics step";
  r.timing = "run";
  r.n = steps;
  r.mean = wall / steps * 1e6;
  r.throughput = steps / wall;
  std::ostringstream x, t;
  x << "\"sim_s\": " << Num(sim) << ", \"wall_s\": " << Num(wall) << ", \"realtime_factor\": " << Num(sim / wall)
    << ", \"messages\": " << sys.publisher().published() << ", \"dropped\": " << sys.publisher().dropped()
    << ", \"tasks\": {";
  char line[160];
  std::snprintf(line, sizeof(line), "system_fast: %.1f s simulated in %.3f s wall: x%.1f realtime\n", sim, wall, sim / wall);
  t << line;
  std::snprintf(line, sizeof(line), "  %-15s %9s %12s %12s %12s\n", "task", "ticks", "exec_mean_us", "exec_max_us", "wall_share");
  t << line;
  double busy = 0;
  for (int i = 0; i < e.num_tasks(); ++i) {
    const auto& st = e.task_stats(i);
    const double share = st.ticks() * st.exec_mean_ms() * 1e-3 / wall;
    busy += share;
    x << (i ? ", " : "") << "\"" << e.task_name(i) << "\": {\"ticks\": " << st.ticks()
      << ", \"exec_mean_us\": " << Num(st.exec_mean_ms() * 1e3) << ", \"exec_max_us\": " << Num(st.exec_max_ms() * 1e3)
      << ", \"wall_share\": " << Num(share) << "}";
    std::snprintf(line, sizeof(line), "  %-15s %9lld %12.3f %12.1f %11.1f%%\n", e.task_name(i).c_str(),
                  static_cast<long long>(st.ticks()), st.exec_mean_ms() * 1e3, st.exec_max_ms() * 1e3, 100 * share);
    t << line;
  }
  x << "}, \"outside_tasks_share\": " << Num(1 - busy);
  std::snprintf(line, sizeof(line), "  %-15s %9s %12s %12s %11.1f%%\n", "(outside tasks)", "", "", "", 100 * (1 - busy));
  t << line;
  r.extra_json = x.str();
  *report += t.str();
  return r;
}

/// The machine's wake-up latency for a 500 Hz loop through the executive's own clock.
Result BenchTimer(const std::string& name, double s, double spin_us) {
  const int64_t period = 2'000'000;
  ttbot::rt::ExecutiveClock clock(ttbot::rt::ClockMode::kRealtime, static_cast<int64_t>(spin_us * 1e3));
  const auto n = static_cast<int64_t>(s * 1e9 / period);
  std::vector<double> late;
  late.reserve(n);
  clock.Start();
  for (int64_t k = 1; k <= n; ++k) {
    clock.SleepUntilNs(k * period);
    late.push_back(static_cast<double>(clock.NowNs() - k * period));
  }
  const double wall = clock.NowNs() * 1e-9;
  Result r;
  r.name = name;
  r.unit = "us late";
  r.timing = "500 Hz";
  r.n = n;
  r.throughput = n / wall;
  const int64_t over = std::count_if(late.begin(), late.end(), [&](double v) { return v > period; });
  std::vector<double> sorted = late;
  std::sort(sorted.begin(), sorted.end());
  const double p999 = Quantile(sorted, 0.999) * 1e-3;
  r.extra_json = "\"spin_us\": " + Num(spin_us) + ", \"p999\": " + Num(p999) +
                 ", \"over_one_period\": " + std::to_string(over) + ", \"period_us\": " + Num(period * 1e-3);
  char note[128];
  std::snprintf(note, sizeof(note), "lateness; p999 %.1f us, %lld > one period, spin %.0f us", p999,
                static_cast<long long>(over), spin_us);
  r.note = note;
  Summarize(std::move(late), &r);
  return r;
}

// --- command line and output --------------------------------------------------------------------

struct Options {
  double seconds = 2.0;
  double sim_seconds = 30.0;
  double spin_us = ttbot::rt::ExecutiveConfig{}.spin_us;  // what ttbot-rt waits with by default
  std::string json;
  std::vector<std::string> only;
  bool list = false;
};

struct Bench {
  const char* name;
  const char* what;
};

constexpr Bench kBenches[] = {
    {"clock_read", "one CLOCK_MONOTONIC read (the cost inside every per-call figure)"},
    {"ball_free_flight", "BallSimulator::Step, 1 ms, two idle rackets, no contact"},
    {"ball_table_bounce", "BallSimulator::Step, 1 ms, one table bounce"},
    {"ball_racket_hit", "BallSimulator::Step, 1 ms, hit by a swinging racket"},
    {"wam_fk", "kinematics::WamForwardKinematics (frames 0..7 and tool)"},
    {"wam_jacobian", "kinematics::WamToolJacobian from frames"},
    {"controller", "InverseDynamicsController::Compute on the arm-only model"},
    {"arm_model_mj_step", "mj_step on the arm-only model (floor under world_step_idle)"},
    {"world_step_idle", "World::Step, launcher off (arm only)"},
    {"world_step", "World::Step, default config (serves every 2 s)"},
    {"world_step_in_flight", "World::Step, always a ball in flight"},
    {"publish_robot_state", "Publisher::Publish(robot_state_t), memq://, ring drained"},
    {"publish_loop_stats", "Publisher::Publish(loop_stats_t, 5 tasks), memq://, ring drained"},
    {"prediction", "FlightPredictor::Predict + striking-point set H + selection, served flights"},
    {"hitting_state", "RacketHittingState::Compute for striking points of served flights"},
    {"racket_ik", "RacketIk::Solve, warm started, for those hitting states"},
    {"plan_check", "CheckPlan of a 0.4 s hitting quintic (limits, table clearance)"},
    {"replan", "StrikePlanner::OnBallState: the whole replan (prediction .. checked quintic)"},
    {"triangulation", "Triangulator::Solve for one ball frame set (2-4 views, gating)"},
    {"ball_filter", "BallFilter::Update, 9-state EKF with spin (default), one 200 Hz point of a served flight"},
    {"ball_filter_nospin", "BallFilter::Update, 6-state EKF (estimate_spin false), same points"},
    {"racket_pose", "RacketPoseEstimator::Estimate for one 3-camera racket frame set (synthetic masks)"},
    {"render_opponent_camera", "OpponentCameraRenderer::Render, one 640x480 frame of a stroke"},
    {"racket_crf_update", "RacketCrfTracker::Update + RacketMask, one opponent-camera frame"},
    {"racket_frameset", "3 x (CRF update + racket pixels) + RacketPoseEstimator, one 3-camera racket frame set"},
    {"render_ball_camera", "BallCameraRenderer::Render, one ball-camera frame of a served flight"},
    {"detect_ball_roi", "BallDetector::Detect in ROI mode (hinted with the true centre)"},
    {"detect_ball_acquire", "BallDetector::Detect, full-frame search (track reset every frame)"},
    {"detect_ball", "BallDetector::Detect through served flights, no hints (ROI and acquisition)"},
    {"ball_frameset", "4 x BallDetector::Detect (hinted) + BallPipeline::Process, one 4-camera frame set"},
    {"gp_query", "GpTargetPredictor: one query (X and Z, mean and variance), n 7800 x 15 inputs, B 100, blocks <= 64"},
    {"policy_step", "LspiPolicy::Decide: one racket-frame step of the learned policy, 7 state entries, K 200"},
    {"striking_select", "LearnedStrikingSelector::Select: eqs. (2)-(7) over |H| 256, database N 99 of U_N 100"},
    {"opponent_update", "Opponent::Update per 1 ms physics step (perception, aim, swing)"},
    {"decode_control", "control_command_t decode of one TT_CONTROL message (beside verify_control)"},
    {"verify_control", "MessageVerifier::Check of one signed TT_CONTROL message (HMAC-SHA256, counter)"},
    {"decode_racket_model", "racket_tracker_model_t decode of the shipped model (beside verify_racket_model)"},
    {"verify_racket_model", "MessageVerifier::Check of the same model, signed"},
    {"system_fast", "rt::System on the fast clock for --sim-seconds (realtime factor, task exec)"},
    {"timer_sleep", "500 Hz clock_nanosleep(TIMER_ABSTIME), lateness of each wake-up"},
    {"timer_sleep_spin", "same, then busy wait from --spin-us before the release"},
};

[[noreturn]] void Usage(const std::string& why) {
  std::fprintf(stderr,
               "ttbot-bench: %s\n"
               "usage: ttbot-bench [--only NAME[,NAME]] [--seconds S] [--sim-seconds N] [--spin-us US]\n"
               "                   [--json PATH] [--list]\n",
               why.c_str());
  std::exit(2);
}

double ParsePositive(const std::string& flag, const char* text) {
  char* end = nullptr;
  const double v = std::strtod(text, &end);
  if (end == text || *end != '\0' || !(v >= 0) || !std::isfinite(v))
    Usage(flag + " expects a non-negative number, got '" + text + "'");
  return v;
}

Options Parse(int argc, char** argv) {
  Options o;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    auto value = [&]() -> const char* {
      if (i + 1 >= argc) Usage(a + " needs a value");
      return argv[++i];
    };
    if (a == "--only") {
      std::stringstream names(value());
      for (std::string n; std::getline(names, n, ',');) {
        if (std::none_of(std::begin(kBenches), std::end(kBenches), [&](const Bench& b) { return n == b.name; }))
          Usage("unknown benchmark '" + n + "' (--list shows them)");
        o.only.push_back(n);
      }
    } else if (a == "--seconds") {
      o.seconds = ParsePositive(a, value());
    } else if (a == "--sim-seconds") {
      o.sim_seconds = ParsePositive(a, value());
    } else if (a == "--spin-us") {
      o.spin_us = ParsePositive(a, value());
    } else if (a == "--json") {
      o.json = value();
    } else if (a == "--list") {
      o.list = true;
    } else {
      Usage(a == "--help" || a == "-h" ? "help" : "unknown argument '" + a + "'");
    }
  }
  if (o.seconds <= 0 || o.sim_seconds <= 0) Usage("--seconds and --sim-seconds must be positive");
  return o;
}

std::string ReadFirstLine(const char* path) {
  std::ifstream f(path);
  std::string s;
  std::getline(f, s);
  return s.empty() ? "unknown" : s;
}

Result Run(const std::string& n, const Options& o, std::string* report) {
  const double s = o.seconds;
  if (n == "clock_read") return BenchClockRead(s);
  if (n == "ball_free_flight") return BenchBallFreeFlight(s);
  if (n == "ball_table_bounce") return BenchBallTableBounce(s);
  if (n == "ball_racket_hit") return BenchBallRacketHit(s);
  if (n == "wam_fk") return BenchWamFk(s);
  if (n == "wam_jacobian") return BenchWamJacobian(s);
  if (n == "controller") return BenchController(s);
  if (n == "arm_model_mj_step") return BenchArmModelStep(s);
  if (n == "world_step_idle") return BenchWorldStep(n, s, 0);
  if (n == "world_step") return BenchWorldStep(n, s, 1);
  if (n == "world_step_in_flight") return BenchWorldStep(n, s, 2);
  if (n == "publish_robot_state") return BenchPublishRobotState(s);
  if (n == "publish_loop_stats") return BenchPublishLoopStats(s);
  if (n == "prediction") return BenchPrediction(s);
  if (n == "hitting_state") return BenchHittingState(s);
  if (n == "racket_ik") return BenchRacketIk(s);
  if (n == "plan_check") return BenchPlanCheck(s);
  if (n == "replan") return BenchReplan(s);
  if (n == "opponent_update") return BenchOpponent(s);
  if (n == "gp_query") return BenchGpQuery(s);
  if (n == "decode_control") return BenchDecodeControl(s);
  if (n == "verify_control") return BenchVerifyControl(s);
  if (n == "decode_racket_model") return BenchDecodeRacketModel(s);
  if (n == "verify_racket_model") return BenchVerifyRacketModel(s);
  if (n == "policy_step") return BenchPolicyStep(s);
  if (n == "striking_select") return BenchStrikingSelect(s);
  if (n == "render_opponent_camera") return BenchRenderOpponentCamera(s);
  if (n == "racket_crf_update") return BenchRacketCrfUpdate(s);
  if (n == "racket_frameset") return BenchRacketFrameset(s);
  if (n == "triangulation") return BenchTriangulation(s);
  if (n == "ball_filter") return BenchBallFilter(n, s, true);
  if (n == "ball_filter_nospin") return BenchBallFilter(n, s, false);
  if (n == "racket_pose") return BenchRacketPose(s);
  if (n == "render_ball_camera") return BenchRenderBallCamera(s);
  if (n == "detect_ball_roi") return BenchDetectBallRoi(s);
  if (n == "detect_ball_acquire") return BenchDetectBallAcquire(s);
  if (n == "detect_ball") return BenchDetectBall(s);
  if (n == "ball_frameset") return BenchBallFrameset(s);
  if (n == "system_fast") return BenchSystemFast(o.sim_seconds, report);
  if (n == "timer_sleep") return BenchTimer(n, s, 0.0);
  if (n == "timer_sleep_spin") return BenchTimer(n, s, o.spin_us);
  throw std::logic_error("no benchmark " + n);
}

void PrintRow(const Result& r) {
  std::printf("%-21s %-11s %10lld %10.3f %10.3f %10.3f %10.3f %13.0f%s%s\n", r.name.c_str(), r.timing.c_str(),
              static_cast<long long>(r.n), r.mean, r.p50, r.p99, r.max, r.throughput, r.note.empty() ? "" : "  ",
              r.note.c_str());
}

}  // namespace

int main(int argc, char** argv) {
  const Options o = Parse(argc, argv);
  if (o.list) {
    for (const Bench& b : kBenches) std::printf("%-21s %s\n", b.name, b.what);
    return 0;
  }
  const std::string clocksource = ReadFirstLine("/sys/devices/system/clocksource/clocksource0/current_clocksource");
  const unsigned cpus = std::thread::hardware_concurrency();
  std::printf("ttbot-bench %s: %.3g s per benchmark, clocksource %s, %u CPUs\n", TTBOT_VERSION, o.seconds,
              clocksource.c_str(), cpus);
  std::printf("%-21s %-11s %10s %10s %10s %10s %10s %13s\n", "benchmark", "timing", "n", "mean_us", "p50_us",
              "p99_us", "max_us", "calls/s");
  std::vector<Result> results;
  std::string report;
  try {
    for (const Bench& b : kBenches) {
      if (!o.only.empty() && std::find(o.only.begin(), o.only.end(), b.name) == o.only.end()) continue;
      results.push_back(Run(b.name, o, &report));
      PrintRow(results.back());
      std::fflush(stdout);
    }
  } catch (const std::exception& e) {
    std::fprintf(stderr, "ttbot-bench: %s\n", e.what());
    return 1;
  }
  if (!report.empty()) std::printf("\n%s", report.c_str());

  if (!o.json.empty()) {
    std::ostringstream out;
    out << "{\n  \"version\": \"" << TTBOT_VERSION << "\", \"seconds\": " << Num(o.seconds)
        << ", \"clocksource\": \"" << clocksource << "\", \"cpus\": " << cpus << ",\n  \"benchmarks\": [";
    for (std::size_t i = 0; i < results.size(); ++i) {
      const Result& r = results[i];
      out << (i ? ",\n" : "\n") << "    {\"name\": \"" << r.name << "\", \"unit\": \"" << r.unit << "\", \"timing\": \""
          << r.timing << "\", \"mean\": " << Num(r.mean) << ", \"p50\": " << Num(r.p50) << ", \"p99\": " << Num(r.p99)
          << ", \"max\": " << Num(r.max) << ", \"throughput\": " << Num(r.throughput) << ", \"n\": " << r.n
          << (r.extra_json.empty() ? "" : ", ") << r.extra_json << "}";
    }
    out << "\n  ]\n}\n";
    try {
      ttbot::common::WriteFileAtomically(o.json, out.str());
    } catch (const std::runtime_error& e) {
      std::fprintf(stderr, "ttbot-bench: %s\n", e.what());
      return 1;
    }
  }
  return 0;
}
