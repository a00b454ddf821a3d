#pragma once
// Receives TT_CONTROL commands on its own thread (never in a tick) and exposes them as atomics
// that the executive reads between ticks.

#include <lcm/lcm.h>

#include <atomic>
#include <thread>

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
  int received() const { return received_.load(); }

 private:
  static void OnMessage(const lcm_recv_buf_t* rbuf, const char* channel, void* self);
  void Loop();

  lcm_t* lcm_;
  lcm_subscription_t* subscription_ = nullptr;
  std::atomic<bool> shutdown_{false};
  std::atomic<bool> running_{true};
  std::atomic<int> serves_{0};
  std::atomic<int> received_{0};
  std::atomic<bool> stop_{false};
  std::thread thread_;
};

}  // namespace ttbot::wire
