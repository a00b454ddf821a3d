#pragma once
// Counts the messages that arrive on one subscribed channel and those refused, and reports
// refusals on stderr without letting a flood of bad input flood the terminal: at most one line
// per channel per `interval` (1 s), which names the latest reason and how many refusals went
// unreported since the previous line.
//
//   ttbot-rt: TT_CONTROL: refused: unknown command 99 (and 1234 more since the last report)
//
// Written by the channel's listener thread; the counters are read by the loop (TT_LOOP_STATS)
// with relaxed atomic loads, so reading never blocks or allocates.

#include <atomic>
#include <cstdint>
#include <cstdio>
#include <string>

namespace ttbot::wire {

class InboundStats {
 public:
  /// `channel` must outlive this (e.g. from channels.h). `out`: where the lines go.
  explicit InboundStats(const char* channel, int64_t interval_ns = 1'000'000'000, std::FILE* out = stderr)
      : channel_(channel), interval_ns_(interval_ns), out_(out) {}

  void Received() { received_.fetch_add(1, std::memory_order_relaxed); }
  /// Counts a refusal and reports it if no line was written for this channel within the
  /// interval. Listener thread only.
  void Refused(const std::string& reason);
  /// Writes the count of refusals left unreported once the interval since the last line has
  /// passed (so the end of a flood is reported too). The listener calls it when idle.
  void ReportSuppressed();

  const char* channel() const { return channel_; }
  int64_t received() const { return received_.load(std::memory_order_relaxed); }
  int64_t refused() const { return refused_.load(std::memory_order_relaxed); }
  int64_t lines() const { return lines_; }  ///< stderr lines written (tests)

 private:
  const char* channel_;
  int64_t interval_ns_;
  std::FILE* out_;
  std::atomic<int64_t> received_{0};
  std::atomic<int64_t> refused_{0};
  int64_t last_line_ns_ = 0;
  bool any_line_ = false;
  int64_t suppressed_ = 0;
  int64_t lines_ = 0;
};

}  // namespace ttbot::wire
