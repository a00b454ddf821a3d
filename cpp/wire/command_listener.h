#pragma once
// Receives TT_CONTROL commands on its own thread (never in a tick) and exposes them as atomics
// that the executive reads between ticks. Undecodable messages and unknown commands are refused:
// counted (stats(), in TT_LOOP_STATS) and reported on stderr at most once a second (inbound_stats.h).

#include <lcm/lcm.h>

#include <atomic>
#include <thread>

#include "wire/inbound_stats.h"

namespace ttbot::wire {

class CommandListener {
 public:
  explicit CommandListener(lcm_t* lcm);  ///< subscribes to TT_CONTROL and starts the thread
  ~CommandListener();
  CommandListener(const CommandListener&) = delete;
  CommandListener& operator=(const CommandListener&) = delete;

  bool shutdown_requested() const { return shutdown_.load(); }
  bool running() const { return running_.load(); }  ///< START/STOP; starts true
  /// Number of SERVE commands not yet taken; taking them resets the count.
  int TakeServeRequests() { return serves_.exchange(0); }
  /// Number of RESET commands (clear a safety fault) not yet taken; taking them resets the count.
  int TakeResetRequests() { return resets_.exchange(0); }
  int received() const { return received_.load(); }
  /// Messages that arrived on TT_CONTROL and those refused.
  const InboundStats& stats() const { return stats_; }

 private:
  static void OnMessage(const lcm_recv_buf_t* rbuf, const char* channel, void* self);
  void Loop();

  lcm_t* lcm_;
  lcm_subscription_t* subscription_ = nullptr;
  std::atomic<bool> shutdown_{false};
  std::atomic<bool> running_{true};
  std::atomic<int> serves_{0};
  std::atomic<int> resets_{0};
  std::atomic<int> received_{0};
  std::atomic<bool> stop_{false};
  InboundStats stats_;
  std::thread thread_;
};

}  // namespace ttbot::wire
