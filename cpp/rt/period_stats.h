#pragma once
// Statistics of one periodic task: period error (start lateness against the absolute release
// time), execution time, missed deadlines. Percentiles come from a fixed histogram (1 us bins up
// to 100 ms) allocated at construction, so Record() never allocates. Missed deadlines are also
// kept as events (CLOCK_MONOTONIC time, count; the first kMaxMissEvents), so that two loops on one
// machine can be compared in time (`ttbot soak --realtime`: which misses the host caused in both).

#include <cstdint>
#include <vector>

namespace ttbot::rt {

/// What stood before a missed tick's start (rt/executive.cc): its start lateness, how much of
/// it the loop spent finishing other tasks' ticks after the release (queued_ns), and which task
/// ran last before it (-1: none). The rest of the lateness is waiting: a wake-up, or a stall.
struct MissCause {
  int64_t lateness_ns = 0;
  int64_t queued_ns = 0;
  int after_task = -1;
};

class PeriodStats {
 public:
  PeriodStats();
  /// lateness_ns: start time minus release time (>= 0); exec_ns: time spent in the callback.
  void Record(int64_t lateness_ns, int64_t exec_ns);
  /// n deadlines missed, found at `monotonic_ns` (CLOCK_MONOTONIC; <= 0: not kept as an event).
  void AddMissed(int64_t n, int64_t monotonic_ns = 0, const MissCause& cause = {});

  int64_t ticks() const { return ticks_; }
  int64_t missed() const { return missed_; }
  double lateness_mean_ms() const;
  double lateness_max_ms() const { return lateness_max_ns_ * 1e-6; }
  /// Quantile q in [0, 1] of the lateness, at 1 us resolution (the max above the histogram).
  double lateness_quantile_ms(double q) const;
  double exec_mean_ms() const;
  double exec_max_ms() const { return exec_max_ns_ * 1e-6; }

  struct MissEvent {
    int64_t monotonic_ns;
    int64_t count;
    MissCause cause;
  };
  static constexpr int kMaxMissEvents = 16384;
  /// The first kMaxMissEvents miss events, in time order.
  const std::vector<MissEvent>& miss_events() const { return miss_events_; }

 private:
  static constexpr int64_t kBinNs = 1000;
  static constexpr int kBins = 100000;
  std::vector<int64_t> histogram_;  // lateness histogram, kBins bins of kBinNs
  std::vector<MissEvent> miss_events_;  // capacity reserved at construction
  int64_t ticks_ = 0;
  int64_t missed_ = 0;
  double lateness_sum_ns_ = 0;
  int64_t lateness_max_ns_ = 0;
  double exec_sum_ns_ = 0;
  int64_t exec_max_ns_ = 0;
};

}  // namespace ttbot::rt
