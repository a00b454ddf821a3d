#pragma once
// The executive's two clocks.
//  - realtime: CLOCK_MONOTONIC; waiting is clock_nanosleep(TIMER_ABSTIME) to `spin_ns` before the
//    absolute deadline, then a busy wait to the deadline itself. The spin hides the wake-up
//    latency of the kernel and, on virtual machines, of the hypervisor (often 0.1-0.5 ms), at
//    the cost of one core busy for spin_ns of every period.
//  - fast: a simulated clock in lock step with the tasks; waiting jumps the clock to the deadline,
//    so a run is as fast as the CPU allows and deterministic for a given seed.

#include <cstdint>
#include <array>
#include <string>

#include "common/enum_names.h"

namespace ttbot::rt {

enum class ClockMode { kRealtime, kFast };
inline const auto& EnumNames(ClockMode) {
  static constexpr std::array<common::EnumName<ClockMode>, 2> k = {{{ClockMode::kRealtime, "realtime"}, {ClockMode::kFast, "fast"}}};
  return k;
}

const char* ClockModeName(ClockMode mode);

/// Nanoseconds of CLOCK_MONOTONIC.
int64_t MonotonicNowNs();

class ExecutiveClock {
 public:
  explicit ExecutiveClock(ClockMode mode, int64_t spin_ns = 0);
  ClockMode mode() const { return mode_; }
  /// Nanoseconds since Start().
  int64_t NowNs() const;
  /// Returns when NowNs() >= t_ns (realtime: sleeps; fast: sets the clock to t_ns). spin false:
  /// realtime sleeps to t_ns itself, no busy wait (for a task whose start may be a wake-up late).
  void SleepUntilNs(int64_t t_ns, bool spin = true);
  /// Time 0 is now, or (realtime, grid_ns > 0) the next instant of CLOCK_MONOTONIC that is
  /// phase_ns past a multiple of grid_ns: two loops on one machine started with the same grid and
  /// different phases keep their releases that far apart.
  void Start(int64_t grid_ns = 0, int64_t phase_ns = 0);
  /// CLOCK_MONOTONIC at time 0 (realtime).
  int64_t origin_ns() const { return origin_ns_; }

 private:
  ClockMode mode_;
  int64_t spin_ns_;
  int64_t origin_ns_ = 0;  // monotonic time of Start() (realtime)
  int64_t sim_ns_ = 0;     // simulated time (fast)
};

}  // namespace ttbot::rt
