#pragma once
// Counters of the interposers in realtime_safety_test_support.c: calls to the allocator and
// to blocking functions made inside a tick while armed.
#include <atomic>

extern "C" {
extern std::atomic<long> ttbot_test_tick_allocations;
extern std::atomic<long> ttbot_test_tick_blocking_calls;
extern std::atomic<int> ttbot_test_armed;
}

namespace ttbot::testing {
struct ArmedCounters {
  ArmedCounters() {
    ttbot_test_tick_allocations = 0;
    ttbot_test_tick_blocking_calls = 0;
    ttbot_test_armed = 1;
  }
  ~ArmedCounters() { ttbot_test_armed = 0; }
  long allocations() const { return ttbot_test_tick_allocations.load(); }
  long blocking_calls() const { return ttbot_test_tick_blocking_calls.load(); }
};
}  // namespace ttbot::testing
