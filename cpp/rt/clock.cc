#include "rt/clock.h"

#include <cerrno>
#include <ctime>
#include <stdexcept>

namespace ttbot::rt {

const char* ClockModeName(ClockMode mode) { return common::NameOf(mode); }

int64_t MonotonicNowNs() {
  timespec ts;
  clock_gettime(CLOCK_MONOTONIC, &ts);
  return static_cast<int64_t>(ts.tv_sec) * 1000000000LL + ts.tv_nsec;
}

ExecutiveClock::ExecutiveClock(ClockMode mode, int64_t spin_ns) : mode_(mode), spin_ns_(spin_ns) {}

void ExecutiveClock::Start(int64_t grid_ns, int64_t phase_ns) {
  const int64_t now = MonotonicNowNs();
  origin_ns_ = now;
  if (mode_ == ClockMode::kRealtime && grid_ns > 0) {
    const int64_t phase = ((phase_ns % grid_ns) + grid_ns) % grid_ns;
    origin_ns_ = (now - phase) / grid_ns * grid_ns + phase;
    if (origin_ns_ < now) origin_ns_ += grid_ns;
  }
  sim_ns_ = 0;
}

int64_t ExecutiveClock::NowNs() const {
  return mode_ == ClockMode::kFast ? sim_ns_ : MonotonicNowNs() - origin_ns_;
}

void ExecutiveClock::SleepUntilNs(int64_t t_ns, bool spin) {
  if (mode_ == ClockMode::kFast) {
    if (t_ns > sim_ns_) sim_ns_ = t_ns;
    return;
  }
  const int64_t abs_ns = origin_ns_ + t_ns;
  const int64_t wake_ns = spin ? abs_ns - spin_ns_ : abs_ns;
  if (MonotonicNowNs() < wake_ns) {
    timespec ts{static_cast<time_t>(wake_ns / 1000000000LL), static_cast<long>(wake_ns % 1000000000LL)};
    while (clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME, &ts, nullptr) == EINTR) {
    }
  }
  while (MonotonicNowNs() < abs_ns) {
  }
}

}  // namespace ttbot::rt
