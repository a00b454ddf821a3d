#pragma once
// Receives TT_CONTROL commands on its own thread (never in a tick) and exposes them as atomics
// that the executive reads between ticks. Undecodable messages and unknown commands are refused:
// counted (stats(), in TT_LOOP_STATS) and reported on stderr at most once a second (inbound_stats.h).
//
// Authentication (wire/message_auth.h), checked here before a command acts: a message with a
// trailer whose MAC, counter or key fails is refused whatever its command; one without a trailer
// is refused when its command must be signed (SHUTDOWN and RESET with sign_shutdown_reset, every
// command with sign_all_commands) and acts otherwise.

#include <lcm/lcm.h>

#include <atomic>
#include <thread>

#include "wire/inbound_stats.h"
#include "wire/message_auth.h"

namespace ttbot::wire {

class CommandListener {
 public:
  /// Subscribes to TT_CONTROL and starts the thread. The default policy asks no signature.
  explicit CommandListener(lcm_t* lcm, const AuthPolicy& auth = {});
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
  AuthPolicy auth_;
  MessageVerifier verifier_;  // listener thread only
  std::thread thread_;
};

}  // namespace ttbot::wire
