// The multi-rate executive: exact tick counts on absolute deadlines, tie-break order, and
// percentile bookkeeping against a sorted reference.
#include "rt/executive.h"

#include <gtest/gtest.h>

#include <sys/time.h>

#include <algorithm>
#include <atomic>
#include <csignal>
#include <ctime>
#include <random>
#include <stdexcept>
#include <thread>
#include <utility>
#include <vector>

namespace ttbot::rt {
namespace {

TEST(Executive, FastClockRunsEveryReleaseExactlyOnce) {
  Executive ex(ClockMode::kFast);
  std::vector<int64_t> count(5, 0);
  std::vector<int64_t> last_release(5, -1);
  const double rates[] = {500, 200, 60, 1, 1000};
  for (int i = 0; i < 5; ++i)
    ex.AddTask("t" + std::to_string(i), rates[i], [&, i](const Tick& t) {
      EXPECT_EQ(t.index, count[i]);
      EXPECT_GT(t.release_ns, last_release[i]);
      // Absolute deadlines: release k is round(k * 1e9 / f), no drift.
      EXPECT_EQ(t.release_ns, static_cast<int64_t>(std::llround(t.index * 1e9 / rates[i])));
      EXPECT_EQ(t.start_ns, t.release_ns);  // the fast clock jumps exactly to the release
      last_release[i] = t.release_ns;
      ++count[i];
    });
  ex.Run(2.0, nullptr);
  EXPECT_EQ(count[0], 1000);
  EXPECT_EQ(count[1], 400);
  EXPECT_EQ(count[2], 120);  // releases at k/60 s for k = 0..119 lie before 2 s
  EXPECT_EQ(count[3], 2);
  EXPECT_EQ(count[4], 2000);
  EXPECT_DOUBLE_EQ(ex.elapsed_s(), 2.0);
  for (int i = 0; i < 5; ++i) EXPECT_EQ(ex.task_stats(i).missed(), 0);
}

TEST(Executive, TiesRunInTheOrderTasksWereAdded) {
  Executive ex(ClockMode::kFast);
  std::vector<int> order;
  ex.AddTask("sense", 500, [&](const Tick&) { order.push_back(0); });
  ex.AddTask("physics", 1000, [&](const Tick&) { order.push_back(1); });
  ex.Run(0.003, nullptr);
  // t=0: sense, physics; t=1ms: physics; t=2ms: sense, physics.
  EXPECT_EQ(order, (std::vector<int>{0, 1, 1, 0, 1}));
}

TEST(Executive, StopFlagEndsTheRun) {
  Executive ex(ClockMode::kFast);
  std::atomic<bool> stop{false};
  int n = 0;
  ex.AddTask("t", 1000, [&](const Tick&) {
    if (++n == 10) stop.store(true);
  });
  ex.Run(0, &stop);  // 0 = forever, so only the flag ends it
  EXPECT_EQ(n, 10);
}

TEST(Executive, RealtimeClockKeepsItsRate) {
  Executive ex(ClockMode::kRealtime);
  int n = 0;
  ex.AddTask("t", 500, [&](const Tick&) { ++n; });
  ex.Run(0.2, nullptr);
  // 100 releases lie before 0.2 s; a late one still runs, a skipped one does not and is counted
  // missed. How many a loaded machine skips is the host's (ttbot soak --realtime measures it
  // beside a bare timer loop); what the executive owes is that every release is run or counted.
  const int64_t missed = ex.task_stats(0).missed();
  EXPECT_LE(n, 100);
  EXPECT_GE(n + missed, 100);
  EXPECT_GE(n, 1);
  EXPECT_GE(ex.wall_s(), 0.198);
}

// After a stall, a catching-up task runs every release; a skipping one drops the past ones.
TEST(Executive, OverrunSkipsOrCatchesUp) {
  for (bool catch_up : {false, true}) {
    Executive ex(ClockMode::kRealtime);
    int n = 0;
    bool stalled = false;
    ex.AddTask("t", 1000, [&](const Tick& t) {
      ++n;
      // A 20 ms stall inside one tick: the first from release 10 on (a host stall before it may
      // have skipped release 10 itself).
      if (t.index >= 10 && !stalled) {
        stalled = true;
        const int64_t until = MonotonicNowNs() + 20000000;
        while (MonotonicNowNs() < until) {
        }
      }
    }, catch_up);
    ex.Run(0.1, nullptr);
    if (catch_up) {
      EXPECT_EQ(n, 100);  // every release before 0.1 s ran
      EXPECT_GE(ex.task_stats(0).missed(), 1);
    } else {
      EXPECT_LE(n, 82);  // ~20 releases skipped
      EXPECT_GE(ex.task_stats(0).missed(), 18);
    }
  }
}

// After a stall on the realtime clock several releases are past at once: the task added first
// (ttbot-rt's control) runs first, not the one whose release is oldest (the world's physics
// catching up), and the others then run every past release as before.
TEST(Executive, AfterAStallTheFirstAddedTaskRunsFirst) {
  Executive ex(ClockMode::kRealtime);
  std::vector<int> order;
  order.reserve(4096);
  int64_t stall_end = 0;
  ex.AddTask("control", 500, [&](const Tick&) { order.push_back(0); });
  ex.AddTask("physics", 1000, [&](const Tick&) { order.push_back(1); }, /*catch_up=*/true);
  ex.AddTask("stall", 100, [&](const Tick& t) {
    order.push_back(2);
    if (t.index == 2) {  // 10.5 ms of work at 20 ms: every task's release passes meanwhile
      const int64_t until = MonotonicNowNs() + 10500000;
      while (MonotonicNowNs() < until) {
      }
      stall_end = static_cast<int64_t>(order.size());
    }
  });
  ex.Run(0.06, nullptr);
  ASSERT_GT(stall_end, 0);
  ASSERT_LT(stall_end, static_cast<int64_t>(order.size()));
  // Physics' oldest release (20 ms + 1 ms) is ~9 ms older than control's latest, yet control goes first.
  EXPECT_EQ(order[stall_end], 0);
  // Physics catches up: every one of its 60 releases ran.
  EXPECT_EQ(std::count(order.begin(), order.end(), 1), 60);
}

// A stall while the loop sleeps to another task's release (here a signal handler that holds the
// thread, as a host holds a virtual CPU): when it wakes, the task added first goes first if it
// came due meanwhile, although the loop had chosen the other before it slept.
std::atomic<int64_t> g_hold_until_ns{0};  // lock-free, so a signal handler may read it
void HoldThread(int) {
  while (MonotonicNowNs() < g_hold_until_ns.load()) {
  }
}

TEST(Executive, AfterAStallInASleepTheFirstAddedTaskRunsFirst) {
  struct sigaction sa {};
  sa.sa_handler = HoldThread;
  ASSERT_EQ(sigaction(SIGALRM, &sa, nullptr), 0);
  Executive ex(ClockMode::kRealtime);
  std::vector<std::pair<int, int64_t>> ran;  // (task, release)
  ran.reserve(64);
  ex.AddTask("control", 50, [&](const Tick& t) { ran.push_back({0, t.release_ns}); });
  ex.AddTask("physics", 100, [&](const Tick& t) { ran.push_back({1, t.release_ns}); }, /*catch_up=*/true,
             /*spin=*/false);
  // At 25 ms the loop sleeps to physics' 30 ms release; the hold lasts to 45 ms, past control's 40 ms.
  const int64_t t0 = MonotonicNowNs();
  g_hold_until_ns = t0 + 45000000;
  itimerval it{};
  it.it_value.tv_usec = 25000;
  ASSERT_EQ(setitimer(ITIMER_REAL, &it, nullptr), 0);
  ex.Run(0.08, nullptr);
  signal(SIGALRM, SIG_DFL);
  // Where physics' 30 ms release ran, control's 40 ms one had run already.
  const auto at = [&](int task, int64_t release) {
    return std::find(ran.begin(), ran.end(), std::pair<int, int64_t>{task, release}) - ran.begin();
  };
  ASSERT_LT(at(1, 30000000), static_cast<std::ptrdiff_t>(ran.size()));
  ASSERT_LT(at(0, 40000000), static_cast<std::ptrdiff_t>(ran.size()));
  EXPECT_LT(at(0, 40000000), at(1, 30000000));
  // Physics still ran every release, its late ones back to back.
  EXPECT_EQ(std::count_if(ran.begin(), ran.end(), [](const auto& e) { return e.first == 1; }), 8);
}

// A miss records what stood before it: here control's 20 ms release came while another task's
// tick (15 ms, 25 ms of work) ran, so its lateness was all queueing behind that task.
TEST(Executive, AMissRecordsTheTickItQueuedBehind) {
  Executive ex(ClockMode::kRealtime);
  ex.AddTask("control", 100, [](const Tick&) {});
  ex.AddTask("cameras", 200, [](const Tick& t) {
    if (t.index == 3) {  // the 15 ms release
      const int64_t until = MonotonicNowNs() + 25000000;
      while (MonotonicNowNs() < until) {
      }
    }
  }, /*catch_up=*/false, /*spin=*/false);
  ex.Run(0.06, nullptr);
  const auto& events = ex.task_stats(0).miss_events();
  ASSERT_FALSE(events.empty());
  const MissCause& c = events.front().cause;
  EXPECT_EQ(c.after_task, 1);
  EXPECT_GT(c.lateness_ns, 19000000);            // released at 20 ms, started after 40 ms
  EXPECT_LE(c.queued_ns, c.lateness_ns);
  EXPECT_GT(c.queued_ns, c.lateness_ns - 1000000);  // all but the loop's own step after the tick
}

// A task with own_thread runs, on the realtime clock, on a second thread (started by the
// executive, its start hook first); the others stay on the caller's. The two threads' ticks take
// turns: never two at once. Every release is accounted for on both.
TEST(Executive, AnOwnThreadTaskRunsApartAndTicksTakeTurns) {
  Executive ex(ClockMode::kRealtime);
  std::atomic<int> inside{0}, most_inside{0};
  std::thread::id control_id, physics_id, hook_id;
  auto enter = [&] {
    const int n = ++inside;
    int m = most_inside.load();
    while (n > m && !most_inside.compare_exchange_weak(m, n)) {
    }
    const int64_t until = MonotonicNowNs() + 20000;  // 20 us of work, so overlaps would show
    while (MonotonicNowNs() < until) {
    }
    --inside;
  };
  ex.AddTask("control", 500, [&](const Tick&) { control_id = std::this_thread::get_id(); enter(); },
             /*catch_up=*/false, /*spin=*/true, /*own_thread=*/true);
  ex.AddTask("physics", 1000, [&](const Tick&) { physics_id = std::this_thread::get_id(); enter(); },
             /*catch_up=*/true, /*spin=*/false);
  ex.SetOwnThreadStart([&] { hook_id = std::this_thread::get_id(); });
  ex.Run(0.3, nullptr);
  EXPECT_EQ(physics_id, std::this_thread::get_id());
  EXPECT_NE(control_id, std::this_thread::get_id());
  EXPECT_EQ(hook_id, control_id);
  EXPECT_EQ(most_inside.load(), 1);
  // Every release: run, or skipped after an overrun and counted missed (a late tick is in both).
  EXPECT_GE(ex.task_stats(0).ticks() + ex.task_stats(0).missed(), 150);
  EXPECT_LE(ex.task_stats(0).ticks(), 150);
  EXPECT_EQ(ex.task_stats(1).ticks(), 300);  // physics catches up: all of its releases ran
}

// A task of the second thread that throws ends the whole run, and Run rethrows it.
TEST(Executive, AThrowOnTheOwnThreadEndsTheRunAndIsRethrown) {
  Executive ex(ClockMode::kRealtime);
  int physics = 0;
  ex.AddTask("control", 500, [](const Tick& t) { if (t.index == 5) throw std::runtime_error("control failed"); },
             false, true, /*own_thread=*/true);
  ex.AddTask("physics", 1000, [&](const Tick&) { ++physics; }, true, false);
  const int64_t t0 = MonotonicNowNs();
  EXPECT_THROW(ex.Run(0, nullptr), std::runtime_error);  // 0: forever, unless it ends the run
  EXPECT_LT(MonotonicNowNs() - t0, 2000000000);
  EXPECT_GT(physics, 5);
}

// On the fast clock own_thread changes nothing: one thread, the same order of ticks.
TEST(Executive, OnTheFastClockAnOwnThreadTaskStaysInLockStep) {
  std::vector<std::pair<int, int64_t>> order[2];
  for (int own = 0; own < 2; ++own) {
    Executive ex(ClockMode::kFast);
    order[own].reserve(1024);
    ex.AddTask("control", 500, [&](const Tick& t) { order[own].push_back({0, t.release_ns}); }, false, true, own == 1);
    ex.AddTask("cameras", 200, [&](const Tick& t) { order[own].push_back({1, t.release_ns}); }, false, false);
    ex.AddTask("physics", 1000, [&](const Tick& t) { order[own].push_back({2, t.release_ns}); }, true, false);
    ex.SetOwnThreadStart([] { ADD_FAILURE() << "no second thread on the fast clock"; });
    ex.Run(0.1, nullptr);
  }
  EXPECT_EQ(order[0].size(), 50u + 20u + 100u);
  EXPECT_EQ(order[0], order[1]);
}

// A task added with spin false sleeps to its releases: the loop's thread does not busy-wait for
// them (ttbot-rt spins only for the control task's). The thread's CPU time tells the two apart.
TEST(Executive, OnlySpinningTasksBusyWait) {
  auto thread_cpu_s = [] {
    timespec ts;
    clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
    return ts.tv_sec + ts.tv_nsec * 1e-9;
  };
  double cpu[2];
  for (bool spin : {false, true}) {
    Executive ex(ClockMode::kRealtime, /*spin_ns=*/500000);
    int n = 0;
    ex.AddTask("t", 1000, [&](const Tick&) { ++n; }, /*catch_up=*/false, spin);
    const double c0 = thread_cpu_s();
    ex.Run(0.2, nullptr);
    cpu[spin] = thread_cpu_s() - c0;
    EXPECT_GE(n + ex.task_stats(0).missed(), 200);
  }
  // Spinning: ~0.5 ms of every 1 ms period, 0.1 s (less when the thread is preempted); sleeping:
  // the ticks and the wake-ups only.
  EXPECT_LT(cpu[0], 0.03) << "spin false busy-waited";
  EXPECT_GT(cpu[1], 3.0 * cpu[0]);
}

TEST(ExecutiveClock, APhasedStartIsTheNextInstantOnTheGrid) {
  for (const auto& [grid, phase] : {std::pair<int64_t, int64_t>{2000000, 0}, {2000000, 1000000}, {2000000, 2500000},
                                     {16666667, -1}}) {
    ExecutiveClock c(ClockMode::kRealtime);
    const int64_t before = MonotonicNowNs();
    c.Start(grid, phase);
    const int64_t o = c.origin_ns();
    EXPECT_EQ(o % grid, ((phase % grid) + grid) % grid) << grid << " " << phase;
    EXPECT_GE(o, before);
    EXPECT_LT(o - before, grid + 1000000);  // the next grid point (a read's delay aside)
  }
  ExecutiveClock now(ClockMode::kRealtime);
  const int64_t before = MonotonicNowNs();
  now.Start();  // no grid: time 0 is now
  EXPECT_GE(now.origin_ns(), before);
  EXPECT_LT(now.origin_ns() - before, 1000000);
}

TEST(PeriodStats, QuantilesMatchASortedReference) {
  PeriodStats st;
  std::mt19937 rng(4);
  std::exponential_distribution<double> d(1.0 / 40000.0);  // mean 40 us
  std::vector<int64_t> values;
  for (int i = 0; i < 20000; ++i) {
    const auto v = static_cast<int64_t>(d(rng));
    values.push_back(v);
    st.Record(v, 10);
  }
  std::sort(values.begin(), values.end());
  const double ref_p99_ms = values[static_cast<size_t>(std::ceil(0.99 * values.size())) - 1] * 1e-6;
  EXPECT_NEAR(st.lateness_quantile_ms(0.99), ref_p99_ms, 0.001);  // 1 us bins
  EXPECT_DOUBLE_EQ(st.lateness_max_ms(), values.back() * 1e-6);
  double sum = 0;
  for (auto v : values) sum += v;
  EXPECT_NEAR(st.lateness_mean_ms(), sum / values.size() * 1e-6, 1e-12);
  EXPECT_EQ(st.ticks(), 20000);
}

}  // namespace
}  // namespace ttbot::rt
