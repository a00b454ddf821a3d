// No heap allocation and no blocking call inside a tick. First a self-check that the counters
// do see allocations, locks and sleeps inside a TickScope; then the executive with the
// publisher; then the whole ttbot-rt loop (world, controller, wire) on the fast clock; then the
// loop swapping in a model pushed over LCM.
#include "realtime_safety.h"

#include <gtest/gtest.h>

#include <memory>
#include <mutex>
#include <thread>
#include <utility>
#include <vector>

#include <ttbot_msgs/loop_stats_t.hpp>
#include <ttbot_msgs/robot_state_t.hpp>

#include "rt/executive.h"
#include "rt/system.h"
#include "rt/tick_scope.h"
#include "wire/channels.h"
#include "wire/publisher.h"
#include "wire/racket_tracker_model_message.h"

namespace ttbot::rt {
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

// Runs the loop on the fast clock under the counters; returns (allocations, blocking calls).
std::pair<long, long> RunCounted(System* system) {
  Armed armed;
  system->Run(nullptr);
  return {armed.allocations(), armed.blocking_calls()};
}

SystemConfig FastConfig(double seconds) {
  SystemConfig config;
  config.executive.clock = ClockMode::kFast;
  config.executive.duration_s = seconds;
  config.lcm.url = "memq://";
  return config;
}

// The whole ttbot-rt loop (world physics with serves, bounces and rackets, the striking pipeline
// replanning at every ball state, the controller, the stroke judge, every publication) on the
// fast clock: not one allocation or blocking call inside any tick.
TEST(RealtimeSafety, WholeLoopNeitherAllocatesNorBlocks) {
  System system(FastConfig(4.0));  // serves at 1 s and 3 s, bounces, landing on the floor
  const auto [allocations, blocking] = RunCounted(&system);
  EXPECT_EQ(allocations, 0);
  EXPECT_EQ(blocking, 0);
  // The run did the work it is meant to show: serves, contacts, every task ticking.
  EXPECT_EQ(system.world().flight_id(), 2);
  EXPECT_GT(system.world().contacts(sim::Contact::kTable), 0);
  EXPECT_EQ(system.executive().task_stats(0).ticks(), 2000);  // control, 500 Hz for 4 s
  EXPECT_EQ(system.publisher().dropped(), 0u);
  EXPECT_GT(system.planner().plan().plan_id, 50);  // replanned through the first stroke
  EXPECT_GE(system.strokes().hit, 1);
}

// The same with rallies: the opponent's planning (prediction, aim) and swing, the referee and the
// robot's strokes against its balls.
TEST(RealtimeSafety, RalliesNeitherAllocateNorBlock) {
  SystemConfig config = FastConfig(12.0);
  config.world.opponent.enabled = true;
  System system(config);
  const auto [allocations, blocking] = RunCounted(&system);
  EXPECT_EQ(allocations, 0);
  EXPECT_EQ(blocking, 0);
  EXPECT_GE(system.rallies().rallies, 1);
  EXPECT_GE(system.rallies().opponent_strokes, 2);
  EXPECT_EQ(system.publisher().dropped(), 0u);
}

// A CRF model pushed over LCM mid-run (rt/live_models.h): decoded, validated and built on the
// listener thread, swapped in by the racket tick, the old trackers freed off the loop — no
// allocation or blocking call in any tick, the swap included.
TEST(RealtimeSafety, SwappingInAPushedModelNeitherAllocatesNorBlocks) {
  SystemConfig config = FastConfig(4.0);
  config.world.opponent.enabled = true;
  System system(config);
  const auto msg = wire::RacketTrackerModelMessage(
      perception::LoadRacketTrackerModel(perception::DefaultRacketTrackerModelPath()), 3, 0);
  std::vector<uint8_t> bytes(msg.getEncodedSize());
  msg.encode(bytes.data(), 0, static_cast<int>(bytes.size()));
  std::thread pusher([&] {
    while (system.publisher().published() < 2000) std::this_thread::sleep_for(std::chrono::milliseconds(1));
    lcm_publish(system.models().listener().lcm(), wire::kModelRacketTracker, bytes.data(),
                static_cast<unsigned>(bytes.size()));
  });
  const auto [allocations, blocking] = RunCounted(&system);
  pusher.join();
  EXPECT_EQ(system.models().accepted(), 1);
  EXPECT_EQ(allocations, 0);
  EXPECT_EQ(blocking, 0);
}

}  // namespace
}  // namespace ttbot::rt
