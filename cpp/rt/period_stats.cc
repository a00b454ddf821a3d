#include "rt/period_stats.h"

#include <algorithm>
#include <cmath>

namespace ttbot::rt {

PeriodStats::PeriodStats() : histogram_(kBins + 1, 0) { miss_events_.reserve(kMaxMissEvents); }

void PeriodStats::AddMissed(int64_t n, int64_t monotonic_ns, const MissCause& cause) {
  if (n <= 0) return;
  missed_ += n;
  if (monotonic_ns > 0 && miss_events_.size() < static_cast<std::size_t>(kMaxMissEvents))
    miss_events_.push_back({monotonic_ns, n, cause});  // within the reserved capacity: no allocation
}

void PeriodStats::Record(int64_t lateness_ns, int64_t exec_ns) {
  lateness_ns = std::max<int64_t>(lateness_ns, 0);
  ++ticks_;
  lateness_sum_ns_ += static_cast<double>(lateness_ns);
  lateness_max_ns_ = std::max(lateness_max_ns_, lateness_ns);
  exec_sum_ns_ += static_cast<double>(exec_ns);
  exec_max_ns_ = std::max(exec_max_ns_, exec_ns);
  ++histogram_[std::min<int64_t>(lateness_ns / kBinNs, kBins)];
}

double PeriodStats::lateness_mean_ms() const { return ticks_ ? lateness_sum_ns_ / ticks_ * 1e-6 : 0.0; }
double PeriodStats::exec_mean_ms() const { return ticks_ ? exec_sum_ns_ / ticks_ * 1e-6 : 0.0; }

double PeriodStats::lateness_quantile_ms(double q) const {
  if (ticks_ == 0) return 0.0;
  const int64_t rank = static_cast<int64_t>(std::ceil(q * static_cast<double>(ticks_)));
  int64_t seen = 0;
  for (int i = 0; i < kBins; ++i) {
    seen += histogram_[i];
    // Upper edge of the bin, but never above the observed maximum.
    if (seen >= rank) return std::min<double>((i + 1) * kBinNs, lateness_max_ns_) * 1e-6;
  }
  return lateness_max_ms();
}

}  // namespace ttbot::rt
