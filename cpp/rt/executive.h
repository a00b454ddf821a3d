#pragma once
// A multi-rate executive on absolute deadlines (ros2_control style).
//
// Each task i has a rate f_i; its k-th release is r_i(k) = round(k * 1e9 / f_i) ns after start,
// so no drift accumulates. The loop, in pseudocode:
//
//   clock.Start()
//   while not stopped and min_i r_i(k_i) < duration:
//     between_ticks()                       // outside any tick: command handling, back-pressure
//     i = argmin_i r_i(k_i)                 // ties: the task added first runs first
//     if realtime and r_i(k_i) <= now:      // several releases already past (a stall):
//       i = the first added of the tasks due   //   the first added (control) goes first
//     clock.SleepUntil(r_i(k_i))            // realtime: sleep; fast: jump the simulated clock
//     if realtime and woken late:           // a stall while it slept: a task added before i
//       i = the first added of the tasks due   //   that came due meanwhile goes first
//     t0 = now; { TickScope; task_i(tick) }; t1 = now
//     stats_i.Record(lateness = t0 - r_i(k_i), exec = t1 - t0)
//     if t1 > r_i(k_i + 1): missed_i += 1   // finished after its deadline (the next release), with
//                                           //   its cause: lateness, the part of it spent on other
//                                           //   ticks after r_i(k_i), the task that ran before
//     k_i += 1; if now > r_i(k_i) + period_i and task i does not catch up:
//       skip the releases already past, count them missed
// A task that catches up (the world's physics: simulated time must stay locked to the wall
// clock) instead runs its late releases back to back.
//
// Realtime clock: tasks added with own_thread run this same loop on a second thread, which
// SetOwnThreadStart can give its own scheduling (ttbot-rt: the control task alone on its CPU,
// executive.control_thread). The two threads' ticks, and between_ticks, take turns under one lock
// (rt/tick_lock.h), so the tasks see one tick at a time as on one thread; what the second thread
// gains is its own wake-ups and sleeps, and a CPU of its own. On the fast clock every task runs on
// the caller's thread, in the order above.
//
// Tasks must not allocate or block (see tick_scope.h). Run() allocates only before the first
// release (the task lists, the second thread and its lock).

#include <atomic>
#include <cmath>
#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "rt/clock.h"
#include "rt/period_stats.h"

namespace ttbot::rt {

class TickLock;

struct Tick {
  int64_t index;       ///< k, from 0
  int64_t release_ns;  ///< scheduled start, executive clock
  int64_t start_ns;    ///< actual start
  double period_s;     ///< nominal period 1/f
};

class Executive {
 public:
  using TaskFn = std::function<void(const Tick&)>;

  /// spin_ns: busy-wait margin before each release on the realtime clock (see clock.h).
  explicit Executive(ClockMode mode, int64_t spin_ns = 0);

  /// Adds a task; returns its index. Call before Run(). catch_up: after an overrun, run the late
  /// releases back to back instead of skipping them. spin: wait for its releases with the clock's
  /// busy wait (precise starts, one core busy spin_ns each period); false: a plain sleep, a
  /// wake-up latency late (rt/clock.h).
  /// own_thread: on the realtime clock, run it on the second thread (see above).
  int AddTask(const std::string& name, double rate_hz, TaskFn fn, bool catch_up = false, bool spin = true,
              bool own_thread = false);
  /// Runs first on the second thread (its scheduling: priority, CPU), before its first release.
  void SetOwnThreadStart(std::function<void()> fn) { own_thread_start_ = std::move(fn); }
  /// Realtime clock: time 0 (every task's first release) at the next instant phase_ns past a
  /// multiple of grid_ns of CLOCK_MONOTONIC (rt/clock.h), instead of when Run starts. Call
  /// before Run(); grid_ns <= 0: when Run starts.
  void SetPhase(int64_t grid_ns, int64_t phase_ns) {
    grid_ns_ = grid_ns;
    phase_ns_ = phase_ns;
  }
  /// Runs until `duration_s` of executive time has passed (<= 0: forever) or *stop is true.
  void Run(double duration_s, const std::atomic<bool>* stop, const std::function<void()>& between_ticks = {});

  int num_tasks() const { return static_cast<int>(tasks_.size()); }
  const std::string& task_name(int i) const { return tasks_[i].name; }
  double task_rate_hz(int i) const { return tasks_[i].rate_hz; }
  const PeriodStats& task_stats(int i) const { return tasks_[i].stats; }
  ClockMode mode() const { return clock_.mode(); }
  int64_t now_ns() const { return clock_.NowNs(); }
  /// Executive time at the end of the last Run() [s], and the wall time it took.
  double elapsed_s() const { return elapsed_ns_ * 1e-9; }
  double wall_s() const { return wall_ns_ * 1e-9; }

 private:
  struct Task {
    std::string name;
    double rate_hz;
    double period_ns;
    TaskFn fn;
    bool catch_up = false;
    bool spin = true;
    bool own_thread = false;
    int64_t k = 0;
    PeriodStats stats;
    int64_t Release(int64_t k_) const { return static_cast<int64_t>(std::llround(k_ * period_ns)); }
  };
  /// One thread's loop over its tasks until end_ns, *stop or *stop_too; true when it reached end_ns.
  bool RunLoop(const std::vector<Task*>& tasks, int64_t end_ns, const std::atomic<bool>* stop,
               const std::atomic<bool>* stop_too, const std::function<void()>& between_ticks, TickLock* lock);

  ExecutiveClock clock_;
  std::vector<Task> tasks_;
  std::function<void()> own_thread_start_;
  int64_t grid_ns_ = 0, phase_ns_ = 0;  // SetPhase
  int64_t elapsed_ns_ = 0;
  int64_t wall_ns_ = 0;
};

}  // namespace ttbot::rt
