#pragma once
// Counters of the interposers in realtime_safety_test_support.c: calls to the allocator, to
// blocking functions and system calls, and the fast clock's marked lock-step waits, made inside
// a tick while armed.
#include <atomic>

extern "C" {
extern std::atomic<long> ttbot_test_tick_allocations;
extern std::atomic<long> ttbot_test_tick_blocking_calls;
extern std::atomic<long> ttbot_test_tick_syscalls;
extern std::atomic<long> ttbot_test_tick_lock_step_waits;
extern std::atomic<int> ttbot_test_armed;
}

namespace ttbot::testing {
struct ArmedCounters {
  ArmedCounters() {
    ttbot_test_tick_allocations = 0;
    ttbot_test_tick_blocking_calls = 0;
    ttbot_test_tick_syscalls = 0;
    ttbot_test_tick_lock_step_waits = 0;
    ttbot_test_armed = 1;
  }
  ~ArmedCounters() { ttbot_test_armed = 0; }
  long allocations() const { return ttbot_test_tick_allocations.load(); }
  /// Blocking calls that are not a marked lock-step wait: none allowed.
  long blocking_calls() const { return ttbot_test_tick_blocking_calls.load(); }
  /// Every syscall() made in a tick (blocking or not, e.g. AsyncStage::Submit's FUTEX_WAKE).
  long syscalls() const { return ttbot_test_tick_syscalls.load(); }
  /// Futex waits inside an common::LockStepWait (AsyncStage::Collect(true), the fast clock).
  long lock_step_waits() const { return ttbot_test_tick_lock_step_waits.load(); }
};
}  // namespace ttbot::testing
