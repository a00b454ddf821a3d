#include "wire/inbound_stats.h"

#include <time.h>

namespace ttbot::wire {
namespace {
int64_t MonotonicNs() {
  timespec ts;
  clock_gettime(CLOCK_MONOTONIC, &ts);
  return static_cast<int64_t>(ts.tv_sec) * 1'000'000'000 + ts.tv_nsec;
}
}  // namespace

void InboundStats::Refused(const std::string& reason) {
  refused_.fetch_add(1, std::memory_order_relaxed);
  const int64_t now = MonotonicNs();
  if (any_line_ && now - last_line_ns_ < interval_ns_) {
    ++suppressed_;
    return;
  }
  if (suppressed_ > 0)
    std::fprintf(out_, "ttbot-rt: %s: refused: %s (and %lld more since the last report)\n", channel_, reason.c_str(),
                 static_cast<long long>(suppressed_));
  else
    std::fprintf(out_, "ttbot-rt: %s: refused: %s\n", channel_, reason.c_str());
  std::fflush(out_);
  any_line_ = true;
  last_line_ns_ = now;
  suppressed_ = 0;
  ++lines_;
}

void InboundStats::ReportSuppressed() {
  if (suppressed_ == 0 || MonotonicNs() - last_line_ns_ < interval_ns_) return;
  std::fprintf(out_, "ttbot-rt: %s: refused %lld more messages since the last report\n", channel_,
               static_cast<long long>(suppressed_));
  std::fflush(out_);
  last_line_ns_ = MonotonicNs();
  suppressed_ = 0;
  ++lines_;
}

}  // namespace ttbot::wire
