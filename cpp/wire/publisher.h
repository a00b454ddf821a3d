#pragma once
// Hands messages from the realtime thread to the wire without blocking it.
//
// Publish() encodes the message straight into a preallocated slot of a single-producer /
// single-consumer ring (no allocation, no lock, no system call) and returns false when the
// ring is full (the message is dropped and counted). A background thread takes the slots in
// order, publishes them with lcm_publish and, when a log path is given, appends them to an LCM
// event log (lcm-logger's file format) stamped with the message's own `utime`, so a `fast`
// run writes the same events for the same seed (all but TT_LOOP_STATS, whose execution times
// and wall time are measurements of the machine).

#include <lcm/eventlog.h>
#include <lcm/lcm.h>

#include <atomic>
#include <cstdint>
#include <memory>
#include <string>
#include <thread>
#include <vector>

namespace ttbot::wire {

class Publisher {
 public:
  static constexpr int kSlotBytes = 4096;

  /// url: LCM provider URL ("memq://", "udpm://..."); log_path: "" for no log.
  /// Throws std::runtime_error when LCM or the log cannot be opened.
  Publisher(const std::string& url, const std::string& log_path, int capacity = 4096);
  /// A publisher that sends nothing: no LCM, no thread, no ring; Publish() returns true and
  /// counts the message as discarded. For runs nobody listens to (the outcome episodes, whose
  /// results are read from the System; the ring alone is 16 MB to clear per run).
  struct DiscardAll {};
  explicit Publisher(DiscardAll);
  ~Publisher();  ///< drains the queue, then stops the thread
  Publisher(const Publisher&) = delete;
  Publisher& operator=(const Publisher&) = delete;

  /// Encodes `msg` (an lcm-gen C++ type) for `channel` (a string that outlives the publisher,
  /// e.g. from channels.h). Realtime safe. Returns false if dropped.
  template <class Msg>
  bool Publish(const char* channel, const Msg& msg) {
    if (discard_) {
      discarded_.fetch_add(1, std::memory_order_relaxed);
      return true;
    }
    const uint64_t head = head_.load(std::memory_order_relaxed);
    if (head - tail_.load(std::memory_order_acquire) >= slots_.size()) return Drop();
    Slot& s = slots_[head % slots_.size()];
    const int n = msg.encode(s.data, 0, kSlotBytes);
    if (n < 0) return Drop();
    s.channel = channel;
    s.size = n;
    s.utime = msg.utime;
    head_.store(head + 1, std::memory_order_release);
    return true;
  }

  /// Waits (outside any tick) until at most `max_pending` messages are queued. The fast clock
  /// uses it as back-pressure so that nothing is ever dropped there.
  void WaitBelow(uint64_t max_pending) const;
  /// Blocks until everything queued so far is published and logged.
  void Flush() const;

  uint64_t published() const { return published_.load(); }
  uint64_t dropped() const { return dropped_.load(); }
  uint64_t discarded() const { return discarded_.load(); }  ///< by a DiscardAll publisher
  bool discards() const { return discard_; }
  uint64_t pending() const { return head_.load() - tail_.load(); }
  int capacity() const { return static_cast<int>(slots_.size()); }
  lcm_t* lcm() const { return lcm_; }  ///< nullptr for a DiscardAll publisher

 private:
  struct Slot {
    const char* channel = nullptr;
    int size = 0;
    int64_t utime = 0;
    uint8_t data[kSlotBytes];
  };
  bool Drop() {
    dropped_.fetch_add(1, std::memory_order_relaxed);
    return false;
  }
  void Loop();

  std::vector<Slot> slots_;
  lcm_t* lcm_ = nullptr;
  lcm_eventlog_t* log_ = nullptr;
  int64_t log_events_ = 0;
  std::atomic<uint64_t> head_{0};
  std::atomic<uint64_t> tail_{0};
  std::atomic<uint64_t> published_{0};
  std::atomic<uint64_t> dropped_{0};
  std::atomic<uint64_t> discarded_{0};
  bool discard_ = false;
  std::atomic<bool> stop_{false};
  std::thread thread_;
};

}  // namespace ttbot::wire
