// No heap allocation and no blocking call inside a tick. First a self-check that the counters
// do see allocations, locks, sleeps and blocking system calls inside a TickScope (and tell a
// marked lock-step wait apart); then AsyncStage's hand-off on either clock; then the executive
// with the publisher; then the whole ttbot-rt loop (world, cameras' images, controller, wire)
// on the fast clock, where the only blocking calls are the marked lock-step waits, and on the
// realtime clock, where there is none; then the loop swapping in models pushed over LCM; and the
// GP target predictor's query and the learned reaction policy's decision step on their own.
#include "realtime_safety.h"

#include <gtest/gtest.h>
#include <linux/futex.h>
#include <sys/syscall.h>
#include <unistd.h>

#include <atomic>
#include <chrono>
#include <cmath>
#include <ctime>
#include <fstream>
#include <memory>
#include <mutex>
#include <thread>
#include <utility>
#include <vector>

#include <ttbot_msgs/loop_stats_t.hpp>
#include <ttbot_msgs/robot_state_t.hpp>

#include "common/async_stage.h"
#include "rt/executive.h"
#include "rt/system.h"
#include "common/tick_scope.h"
#include "wire/channels.h"
#include "wire/publisher.h"
#include "wire/gp_model_message.h"
#include "wire/racket_tracker_model_message.h"
#include "prediction/gp_target_predictor.h"
#include "decision/lspi_policy.h"
#include "support/random_gp_model.h"
#include "support/random_policy_model.h"
#include "wire/policy_model_message.h"
#include "prediction/learned_striking_selector.h"
#include "wire/striking_model_message.h"

namespace ttbot::rt {

using common::AsyncStage;
using common::LockStepWait;
using common::TickScope;
namespace {

using Armed = ttbot::testing::ArmedCounters;

TEST(RealtimeSafety, CountersSeeViolations) {
  Armed armed;
  {
    TickScope tick;
    auto p = std::make_unique<std::vector<double>>(100);  // allocates
    std::mutex m;
    { std::lock_guard<std::mutex> lock(m); }               // locks
    std::this_thread::sleep_for(std::chrono::microseconds(1));  // sleeps
  }
  EXPECT_GE(armed.allocations(), 2);
  EXPECT_GE(armed.blocking_calls(), 2);
  // Outside a tick nothing is counted.
  const long before = armed.allocations();
  auto q = std::make_unique<std::vector<double>>(100);
  EXPECT_EQ(armed.allocations(), before);
}

// A futex wait of 1 us on a word that holds the expected value (it times out).
void RawFutexWait() {
  int word = 0;
  const timespec timeout{0, 1000};
  syscall(SYS_futex, &word, FUTEX_WAIT_PRIVATE, 0, &timeout, nullptr, 0);
}

TEST(RealtimeSafety, CountersSeeBlockingSystemCallsAndTellLockStepWaitsApart) {
  Armed armed;
  {
    TickScope tick;
    RawFutexWait();                                        // blocking
    const timespec t{0, 1000};
    syscall(SYS_nanosleep, &t, nullptr);                   // blocking
    int word = 0;
    syscall(SYS_futex, &word, FUTEX_WAKE_PRIVATE, 1, nullptr, nullptr, 0);  // a syscall, never blocks
    syscall(SYS_getpid);                                   // a syscall, never blocks
  }
  EXPECT_EQ(armed.blocking_calls(), 2);
  EXPECT_EQ(armed.syscalls(), 4);
  EXPECT_EQ(armed.lock_step_waits(), 0);
  {
    TickScope tick;
    LockStepWait lock_step;
    RawFutexWait();  // the marked wait: counted apart
  }
  EXPECT_EQ(armed.blocking_calls(), 2);
  EXPECT_EQ(armed.lock_step_waits(), 1);
  {
    TickScope tick;
    LockStepWait lock_step;
    const timespec t{0, 1000};
    syscall(SYS_nanosleep, &t, nullptr);  // only a futex wait is a lock-step wait
  }
  EXPECT_EQ(armed.blocking_calls(), 3);
  EXPECT_EQ(armed.lock_step_waits(), 1);
  RawFutexWait();  // outside a tick nothing is counted
  EXPECT_EQ(armed.blocking_calls(), 3);
  EXPECT_EQ(armed.syscalls(), 6);
  EXPECT_EQ(armed.lock_step_waits(), 1);
}

// A job that runs until released (or for at most 1 s, so that a Collect that wrongly waits
// fails the test instead of hanging it), so that the tick finds it unfinished.
struct HeldJob {
  std::atomic<bool> release{false};
  int output = 0;
  AsyncStage stage{"held", [this] {
                     const auto give_up = std::chrono::steady_clock::now() + std::chrono::seconds(1);
                     while (!release.load() && std::chrono::steady_clock::now() < give_up)
                       std::this_thread::sleep_for(std::chrono::microseconds(100));
                     output = 7;
                   }};
};

// Realtime clock: Collect(false) on an unfinished job neither blocks nor makes a system call.
TEST(RealtimeSafety, AsyncStageOnTheRealtimeClockNeverBlocks) {
  HeldJob job;
  Armed armed;
  {
    TickScope tick;
    ASSERT_TRUE(job.stage.Submit());
    for (int k = 0; k < 3; ++k) EXPECT_FALSE(job.stage.Collect(/*wait=*/false));
  }
  EXPECT_EQ(armed.allocations(), 0);
  EXPECT_EQ(armed.blocking_calls(), 0);
  EXPECT_EQ(armed.lock_step_waits(), 0);
  EXPECT_EQ(armed.syscalls(), 1);  // Submit's FUTEX_WAKE
  EXPECT_EQ(job.stage.late(), 3);
  EXPECT_EQ(job.stage.waited(), 0);
  job.release = true;
  EXPECT_TRUE(job.stage.Collect(/*wait=*/true));  // outside a tick
  EXPECT_EQ(job.output, 7);
}

// Fast clock: Collect(true) on an unfinished job blocks, and that wait is a marked lock-step
// wait, not a blocking call; a finished job is collected without one.
TEST(RealtimeSafety, AsyncStageOnTheFastClockWaitsOnlyInTheLockStep) {
  HeldJob job;
  Armed armed;
  std::thread releaser([&] {  // started outside the tick (creating a thread allocates)
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
    job.release = true;
  });
  {
    TickScope tick;
    ASSERT_TRUE(job.stage.Submit());
    EXPECT_TRUE(job.stage.Collect(/*wait=*/true));
  }
  releaser.join();
  EXPECT_EQ(job.output, 7);
  EXPECT_EQ(armed.blocking_calls(), 0);
  EXPECT_GE(armed.lock_step_waits(), 1);
  EXPECT_EQ(job.stage.waited(), 1);
  // A job already finished: no wait.
  job.output = 0;
  ASSERT_TRUE(job.stage.Submit());
  while (job.output != 7) std::this_thread::sleep_for(std::chrono::microseconds(100));
  std::this_thread::sleep_for(std::chrono::milliseconds(1));  // past the worker's store of kDone
  const long waits = armed.lock_step_waits();
  {
    TickScope tick;
    EXPECT_TRUE(job.stage.Collect(/*wait=*/true));
  }
  EXPECT_EQ(armed.lock_step_waits(), waits);
  EXPECT_EQ(job.stage.waited(), 1);
  EXPECT_EQ(armed.blocking_calls(), 0);
  EXPECT_EQ(armed.allocations(), 0);
}

TEST(RealtimeSafety, PublishingFromATickNeitherAllocatesNorBlocks) {
  wire::Publisher pub("memq://", "", 1024);
  Executive ex(ClockMode::kFast);
  ttbot_msgs::robot_state_t state{};
  ttbot_msgs::loop_stats_t stats{};
  stats.n_tasks = 2;
  stats.name = {"a", "b"};
  stats.rate_hz.assign(2, 1.0);
  stats.ticks.assign(2, 0);
  stats.period_error_mean_ms.assign(2, 0);
  stats.period_error_p99_ms.assign(2, 0);
  stats.period_error_max_ms.assign(2, 0);
  stats.exec_time_mean_ms.assign(2, 0);
  stats.exec_time_max_ms.assign(2, 0);
  stats.missed.assign(2, 0);
  ex.AddTask("state", 500, [&](const Tick& t) {
    state.utime = t.release_ns / 1000;
    state.q[0] = t.index;
    pub.Publish("TT_ROBOT_STATE", state);
  });
  ex.AddTask("stats", 50, [&](const Tick& t) {
    stats.ticks[0] = t.index;
    pub.Publish("TT_LOOP_STATS", stats);
  });
  long allocations = -1, blocking = -1;
  {
    Armed armed;
    ex.Run(1.0, nullptr, [&] { pub.WaitBelow(512); });
    allocations = armed.allocations();
    blocking = armed.blocking_calls();
  }
  pub.Flush();
  EXPECT_EQ(allocations, 0);
  EXPECT_EQ(blocking, 0);
  EXPECT_EQ(pub.published(), 550u);
  EXPECT_EQ(pub.dropped(), 0u);
}

struct Counts {
  long allocations, blocking, lock_step_waits, syscalls;
};

// Runs the loop under the counters.
Counts RunCounted(System* system) {
  Armed armed;
  system->Run(nullptr);
  return {armed.allocations(), armed.blocking_calls(), armed.lock_step_waits(), armed.syscalls()};
}

SystemConfig FastConfig(double seconds) {
  SystemConfig config;
  config.executive.clock = ClockMode::kFast;
  config.executive.duration_s = seconds;
  config.lcm.url = "memq://";
  // The model pushes below are unsigned (signatures are checked on the listener thread, never in
  // a tick; wire/message_auth_test.cc tests them).
  config.security.sign_models = config.security.sign_shutdown_reset = false;
  return config;
}

// The whole ttbot-rt loop (world physics with serves, bounces and rackets, the ball cameras'
// images and vision on their own thread, the striking pipeline replanning at every ball state,
// the controller, the stroke judge, every publication) on the fast clock: not one allocation
// inside any tick, and no blocking call but the lock step's waits for the cameras' work.
TEST(RealtimeSafety, WholeLoopNeitherAllocatesNorBlocks) {
  System system(FastConfig(4.0));  // serves at 1 s and 3 s, bounces, landing on the floor
  const Counts n = RunCounted(&system);
  EXPECT_EQ(n.allocations, 0);
  EXPECT_EQ(n.blocking, 0);
  EXPECT_GT(n.lock_step_waits, 0);  // the images path did run, and waited in the lock step
  // The run did the work it is meant to show: serves, contacts, every task ticking.
  EXPECT_EQ(system.world().flight_id(), 2);
  EXPECT_GT(system.world().contacts(sim::Contact::kTable), 0);
  EXPECT_EQ(system.executive().task_stats(0).ticks(), 2000);  // control, 500 Hz for 4 s
  EXPECT_EQ(system.publisher().dropped(), 0u);
  EXPECT_GT(system.planner().plan().plan_id, 50);  // replanned through the first stroke
  EXPECT_GE(system.strokes().hit, 1);
}

// A GP target model of random data (its predictions mean nothing; its cost is real).
prediction::GpTargetModel RandomGp(int n, int inducing, int blocks) {
  test_support::RandomGpOptions o;
  o.n = n;
  o.n_inducing = inducing;
  o.n_blocks = blocks;
  return test_support::RandomGpModel(o);
}

std::vector<uint8_t> GpBytes(const prediction::GpTargetModel& m, int64_t version) {
  return wire::EncodeGpModel(wire::GpModelMessage(m, version, 0));
}

// The same with rallies: the opponent's planning (prediction, aim) and swing, the referee and the
// robot's strokes against its balls, and a GP target model loaded at start (a prediction published
// at every racket frame of an incoming ball).
TEST(RealtimeSafety, RalliesNeitherAllocateNorBlock) {
  SystemConfig config = FastConfig(12.0);
  config.world.opponent.enabled = true;
  config.perception.target_model = ::testing::TempDir() + "/realtime_safety_gp.model";
  {
    const auto b = GpBytes(RandomGp(400, 40, 8), 3);
    std::ofstream(config.perception.target_model, std::ios::binary).write(reinterpret_cast<const char*>(b.data()), b.size());
  }
  System system(config);
  const Counts n = RunCounted(&system);
  EXPECT_EQ(n.allocations, 0);
  EXPECT_EQ(n.blocking, 0);
  EXPECT_GE(system.rallies().rallies, 1);
  EXPECT_GE(system.rallies().opponent_strokes, 2);
  EXPECT_GT(system.robot().target_predictions_published(), 20);
  EXPECT_EQ(system.robot().target_predictor().version(), 3);  // the file's message version
  EXPECT_EQ(system.publisher().dropped(), 0u);
}

// The GP target predictor's query (both axes, mean and variance), many times inside a tick: no
// allocation, no blocking call.
TEST(RealtimeSafety, GpTargetPredictionNeitherAllocatesNorBlocks) {
  prediction::GpTargetPredictor p(RandomGp(600, 50, 12));
  prediction::TargetObservation obs;
  obs.has_racket = obs.has_ball = true;
  prediction::TargetPrediction out;
  double x[15], mean[2], var[2], sum = 0;
  Armed armed;
  {
    TickScope tick;
    for (int q = 0; q < 200; ++q) {
      obs.racket_center = {1.0 + 0.01 * q, 0.1, 1.0};
      obs.ball_vel = {3.0, -0.01 * q, 0.5};
      EXPECT_TRUE(p.Predict(obs, &out));
      sum += out.mean_x + out.var_z;
      for (int i = 0; i < 15; ++i) x[i] = 0.1 * (q % 7) - 0.05 * i;
      p.PredictInputs(x, mean, var);
      sum += mean[1] + var[0];
    }
  }
  EXPECT_TRUE(std::isfinite(sum));
  EXPECT_EQ(armed.allocations(), 0);
  EXPECT_EQ(armed.blocking_calls(), 0);
  EXPECT_EQ(armed.syscalls(), 0);
}

// The learned reaction policy's decision step (Q^ of 4 actions over 200 RBFs, epsilon-greedy),
// many times inside a tick: no allocation, no blocking call.
TEST(RealtimeSafety, LearnedPolicyStepNeitherAllocatesNorBlocks) {
  const decision::LspiPolicyModel m = test_support::RandomPolicyModel(200, 0.2);
  decision::LspiPolicy p(m, 5);
  decision::DecisionInput in;
  in.from_racket_frame = true;
  in.has_swing = true;
  int moves = 0;
  Armed armed;
  {
    TickScope tick;
    for (int q = 0; q < 200; ++q) {
      in.time_since_swing = 0.005 * q;
      in.target.mean_x = 0.01 * (q % 50) - 0.25;
      moves += p.Decide(in).move;
    }
  }
  EXPECT_GT(moves, 0);
  EXPECT_EQ(armed.allocations(), 0);
  EXPECT_EQ(armed.blocking_calls(), 0);
  EXPECT_EQ(armed.syscalls(), 0);
}

// The striking-point paper's selector over |H| = 256 and N = 99 (eqs. 2-7), many times inside a
// tick: no allocation, no blocking call.
TEST(RealtimeSafety, LearnedStrikingSelectionNeitherAllocatesNorBlocks) {
  prediction::LearnedStrikingSelector s(prediction::StrikingDatabaseConfig{}, 9);
  std::vector<prediction::StrikingEntry> d(99);
  for (int i = 0; i < 99; ++i) d[i] = {Eigen::Vector3d(-1.9 + 0.006 * i, -0.8 + 0.016 * i, 0.8 + 0.005 * i), 0.01 * i};
  std::string why;
  ASSERT_TRUE(s.database().Set(d, &why)) << why;
  prediction::StrikingPointSet set;
  for (int j = 0; j < prediction::StrikingPointSet::kCapacity; ++j) {
    prediction::StrikingPoint h;
    h.t = 0.002 * j;
    h.pos = Eigen::Vector3d(-1.3 - 0.0025 * j, -0.6 + 0.0045 * j, 1.2 - 0.0015 * j);
    set.Push(h);
  }
  prediction::StrikingPoint out;
  double sum = 0.0;
  Armed armed;
  {
    TickScope tick;
    for (int q = 0; q < 20; ++q) {
      EXPECT_TRUE(s.Select(set, &out));
      sum += out.t + s.last_choice().draw;
    }
  }
  EXPECT_TRUE(std::isfinite(sum));
  EXPECT_EQ(armed.allocations(), 0);
  EXPECT_EQ(armed.blocking_calls(), 0);
  EXPECT_EQ(armed.syscalls(), 0);
}

// The same loop on the realtime clock (wall clock, the cameras' work collected only when it is
// done): no tick blocks at all, not even for the cameras, and none allocates.
TEST(RealtimeSafety, WholeLoopOnTheRealtimeClockNeverBlocks) {
  SystemConfig config = FastConfig(2.5);  // a serve at 1 s, its bounce and the robot's stroke
  config.executive.clock = ClockMode::kRealtime;
  System system(config);
  const Counts n = RunCounted(&system);
  EXPECT_EQ(n.allocations, 0);
  EXPECT_EQ(n.blocking, 0);
  EXPECT_EQ(n.lock_step_waits, 0);
  EXPECT_GT(n.syscalls, 0);  // the hand-offs to the cameras' thread did run (FUTEX_WAKE)
  EXPECT_GE(system.world().flight_id(), 1);  // a ball was served and seen in the images
  EXPECT_GT(system.executive().task_stats(0).ticks(), 0);
}

// The same with the control task on its own thread (executive.control_thread): its ticks and the
// loop's take turns under the tick lock, outside any tick, so still no tick blocks or allocates;
// every control release is accounted for. (What the robot does is not asserted: on a loaded
// machine a wall-clock run can hold a loop-overrun fault through the serve.)
TEST(RealtimeSafety, WholeLoopWithTheControlThreadNeverBlocks) {
  SystemConfig config = FastConfig(2.5);
  config.executive.clock = ClockMode::kRealtime;
  config.executive.control_thread = true;
  System system(config);
  const Counts n = RunCounted(&system);
  EXPECT_EQ(n.allocations, 0);
  EXPECT_EQ(n.blocking, 0);
  EXPECT_EQ(n.lock_step_waits, 0);
  EXPECT_GE(system.world().flight_id(), 1);
  const PeriodStats& control = system.executive().task_stats(0);
  EXPECT_GE(control.ticks() + control.missed(), 1250);  // 500 Hz for 2.5 s
}

// A CRF model, a GP target model, a reaction policy and a striking database pushed over LCM
// mid-run (rt/live_models.h): decoded, validated and built on the listener thread, swapped in by
// the racket tick, the old trackers, predictor, policy and selector freed off the loop — no
// allocation or blocking call in any tick, the swaps and the learned selector's draws included.
TEST(RealtimeSafety, SwappingInAPushedModelNeitherAllocatesNorBlocks) {
  SystemConfig config = FastConfig(4.0);
  config.world.opponent.enabled = true;
  System system(config);
  const auto msg = wire::RacketTrackerModelMessage(
      perception::LoadRacketTrackerModel(perception::DefaultRacketTrackerModelPath()), 3, 0);
  std::vector<uint8_t> bytes(msg.getEncodedSize());
  msg.encode(bytes.data(), 0, static_cast<int>(bytes.size()));
  const std::vector<uint8_t> gp = GpBytes(RandomGp(400, 40, 8), 4);
  const std::vector<uint8_t> policy =
      wire::EncodePolicyModel(wire::PolicyModelMessage(test_support::RandomPolicyModel(100, 0.1), 6, 0));
  wire::StrikingModel striking;
  for (int i = 0; i < 100; ++i)
    striking.entries.push_back({Eigen::Vector3d(-1.9 + 0.006 * i, -0.6 + 0.004 * i, 0.9 + 0.004 * i), 0.005 * i});
  const std::vector<uint8_t> db = wire::EncodeStrikingModel(wire::StrikingModelMessage(striking, 7, 0));
  std::thread pusher([&] {
    while (system.publisher().published() < 2000) std::this_thread::sleep_for(std::chrono::milliseconds(1));
    lcm_publish(system.models().listener().lcm(), wire::kModelStriking, db.data(), static_cast<unsigned>(db.size()));
    lcm_t* lcm = system.models().listener().lcm();
    lcm_publish(lcm, wire::kModelRacketTracker, bytes.data(), static_cast<unsigned>(bytes.size()));
    lcm_publish(lcm, wire::kModelGp, gp.data(), static_cast<unsigned>(gp.size()));
    lcm_publish(lcm, wire::kModelPolicy, policy.data(), static_cast<unsigned>(policy.size()));
  });
  const Counts n = RunCounted(&system);
  pusher.join();
  EXPECT_EQ(system.models().accepted(), 4);
  EXPECT_EQ(system.models().striking_accepted(), 1);
  const auto* learned = dynamic_cast<const prediction::LearnedStrikingSelector*>(&system.planner().selector());
  ASSERT_NE(learned, nullptr);
  EXPECT_EQ(learned->database().size(), 100);
  EXPECT_EQ(system.robot().target_predictor().version(), 4);
  EXPECT_EQ(system.planner().policy().version(), 6);
  EXPECT_EQ(n.allocations, 0);
  EXPECT_EQ(n.blocking, 0);
}

}  // namespace
}  // namespace ttbot::rt
