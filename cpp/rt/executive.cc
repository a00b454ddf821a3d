#include "rt/executive.h"

#include <algorithm>
#include <cmath>
#include <exception>
#include <memory>
#include <stdexcept>
#include <thread>

#include "common/tick_scope.h"
#include "rt/tick_lock.h"

namespace ttbot::rt {

Executive::Executive(ClockMode mode, int64_t spin_ns) : clock_(mode, spin_ns) {}

int Executive::AddTask(const std::string& name, double rate_hz, TaskFn fn, bool catch_up, bool spin, bool own_thread) {
  if (!(rate_hz > 0.0) || !std::isfinite(rate_hz))
    throw std::invalid_argument("task '" + name + "': rate must be positive");
  Task t;
  t.name = name;
  t.rate_hz = rate_hz;
  t.period_ns = 1e9 / rate_hz;
  t.fn = std::move(fn);
  t.catch_up = catch_up;
  t.spin = spin;
  t.own_thread = own_thread;
  tasks_.push_back(std::move(t));
  return static_cast<int>(tasks_.size()) - 1;
}

void Executive::Run(double duration_s, const std::atomic<bool>* stop, const std::function<void()>& between_ticks) {
  if (tasks_.empty()) throw std::logic_error("Executive::Run: no task");
  const int64_t end_ns = duration_s > 0 ? static_cast<int64_t>(std::llround(duration_s * 1e9)) : INT64_MAX;
  const int64_t wall0 = MonotonicNowNs();
  // The tasks of the second thread (realtime clock only: the fast clock runs all in lock step).
  std::vector<Task*> main_tasks, own_tasks;
  for (auto& t : tasks_) (t.own_thread && clock_.mode() == ClockMode::kRealtime ? own_tasks : main_tasks).push_back(&t);
  if (main_tasks.empty()) throw std::logic_error("Executive::Run: every task on its own thread; one must stay on the caller's");
  clock_.Start(grid_ns_, phase_ns_);
  std::unique_ptr<TickLock> lock;
  if (!own_tasks.empty()) lock = std::make_unique<TickLock>();
  std::atomic<bool> main_done{false}, own_failed{false};
  std::exception_ptr own_error;
  std::thread own;
  if (!own_tasks.empty()) {
    own = std::thread([&] {
      try {
        if (own_thread_start_) own_thread_start_();
        RunLoop(own_tasks, end_ns, &main_done, nullptr, {}, lock.get());
      } catch (...) {
        own_error = std::current_exception();
        own_failed.store(true);  // the caller's loop stops too, and Run rethrows it
      }
    });
  }
  bool reached_end = false;
  try {
    reached_end = RunLoop(main_tasks, end_ns, stop, &own_failed, between_ticks, lock.get());
  } catch (...) {
    main_done.store(true);
    if (own.joinable()) own.join();
    throw;
  }
  main_done.store(true);
  if (own.joinable()) own.join();
  if (own_error) std::rethrow_exception(own_error);
  elapsed_ns_ = reached_end ? end_ns : clock_.NowNs();
  wall_ns_ = MonotonicNowNs() - wall0;
}

namespace {
// Lets go of a taken TickLock (null: none) when it goes out of scope.
struct HeldUntilScopeEnd {
  TickLock* lock;
  ~HeldUntilScopeEnd() {
    if (lock) lock->Unlock();
  }
};
}  // namespace

bool Executive::RunLoop(const std::vector<Task*>& tasks, int64_t end_ns, const std::atomic<bool>* stop,
                        const std::atomic<bool>* stop_too, const std::function<void()>& between_ticks,
                        TickLock* lock) {
  const bool realtime = clock_.mode() == ClockMode::kRealtime;
  int64_t free_at = 0;  // when the last tick ended (executive clock): the loop was busy until then
  int last_task = -1;
  while (!(stop && stop->load(std::memory_order_relaxed)) && !(stop_too && stop_too->load(std::memory_order_relaxed))) {
    // The earliest release; of equal ones, the task added first.
    Task* next = tasks[0];
    int64_t release = next->Release(next->k);
    for (Task* t : tasks) {
      const int64_t r = t->Release(t->k);
      if (r < release) { release = r; next = t; }
    }
    if (release >= end_ns) return true;
    if (between_ticks) {
      if (lock) lock->Lock();
      const HeldUntilScopeEnd held{lock};
      between_ticks();
    }
    // Of the releases already past (realtime clock, after a stall or a long tick), the task
    // added first runs first: the control task does not queue behind the cameras or the world's
    // physics catching up. On the fast clock only equal releases are ever due together, so the
    // order is the one above.
    auto first_added_due = [&](int64_t now) {
      for (Task* t : tasks) {
        if (const int64_t r = t->Release(t->k); r <= now && r < end_ns) {
          release = r;
          next = t;
          return;
        }
      }
    };
    if (const int64_t now = clock_.NowNs(); realtime && release <= now) first_added_due(now);
    clock_.SleepUntilNs(release, next->spin);
    // Woken late (a stall, or a wake-up latency, while it slept): a task added before the one
    // chosen may have come due meanwhile, and goes first as above (the chosen one is due by now,
    // so none added after it is taken instead).
    if (realtime) first_added_due(clock_.NowNs());
    // With a second thread, its ticks and this one's take turns: the wait for the other's tick
    // counts as this one's lateness, and as queued behind another tick.
    const int64_t lock_wait = lock ? lock->Lock() : 0;
    const HeldUntilScopeEnd held{lock};  // to the end of this iteration, or a throw from the task
    const int64_t start = clock_.NowNs();
    const int64_t exec0 = MonotonicNowNs();
    {
      common::TickScope scope;
      next->fn(Tick{next->k, release, start, next->period_ns * 1e-9});
    }
    const int64_t exec_ns = MonotonicNowNs() - exec0;
    next->stats.Record(start - release, exec_ns);

    const int64_t deadline = next->Release(next->k + 1);
    const int64_t done = clock_.NowNs();
    // A miss's cause: the part of its lateness spent on other ticks after its release, the rest
    // waiting (period_stats.h).
    const int64_t queued = std::max<int64_t>(0, std::min(free_at, start) - release) + lock_wait;
    const MissCause cause{start - release, std::min(queued, start - release), last_task};
    if (realtime && done > deadline) next->stats.AddMissed(1, MonotonicNowNs(), cause);
    ++next->k;
    // Re-synchronise after an overrun of more than a period: releases already past are skipped.
    if (realtime && !next->catch_up && done > next->Release(next->k) + next->period_ns) {
      const int64_t k_now = static_cast<int64_t>(std::floor(done / next->period_ns));
      next->stats.AddMissed(k_now - next->k, MonotonicNowNs(), cause);
      next->k = k_now;
    }
    free_at = done;
    last_task = static_cast<int>(next - tasks_.data());
  }
  return false;
}

}  // namespace ttbot::rt
