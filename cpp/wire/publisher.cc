#include "wire/publisher.h"

#include <chrono>
#include <cstring>
#include <stdexcept>

namespace ttbot::wire {

Publisher::Publisher(const std::string& url, const std::string& log_path, int capacity)
    : slots_(static_cast<std::size_t>(capacity)) {
  if (capacity < 1) throw std::invalid_argument("Publisher: capacity must be >= 1");
  lcm_ = lcm_create(url.empty() ? nullptr : url.c_str());
  if (!lcm_) throw std::runtime_error("cannot open LCM with URL '" + url + "'");
  if (!log_path.empty()) {
    log_ = lcm_eventlog_create(log_path.c_str(), "w");
    if (!log_) {
      lcm_destroy(lcm_);
      throw std::runtime_error("cannot open the log file '" + log_path + "' for writing");
    }
  }
  thread_ = std::thread([this] { Loop(); });
}

Publisher::Publisher(DiscardAll) : discard_(true) {}

Publisher::~Publisher() {
  stop_.store(true);
  if (thread_.joinable()) thread_.join();
  if (log_) lcm_eventlog_destroy(log_);
  if (lcm_) lcm_destroy(lcm_);
}

void Publisher::Loop() {
  for (;;) {
    const uint64_t tail = tail_.load(std::memory_order_relaxed);
    if (tail == head_.load(std::memory_order_acquire)) {
      if (stop_.load()) return;  // stop only once drained
      // Polling, not a condition variable: the producer must never make a system call. 0.5 ms
      // keeps the wire's latency low without waking a core 10000 times a second.
      std::this_thread::sleep_for(std::chrono::microseconds(500));
      continue;
    }
    Slot& s = slots_[tail % slots_.size()];
    lcm_publish(lcm_, s.channel, s.data, static_cast<unsigned>(s.size));
    if (log_) {
      lcm_eventlog_event_t ev;
      ev.eventnum = log_events_++;
      ev.timestamp = s.utime;
      ev.channellen = static_cast<int32_t>(std::strlen(s.channel));
      ev.datalen = s.size;
      ev.channel = const_cast<char*>(s.channel);
      ev.data = s.data;
      lcm_eventlog_write_event(log_, &ev);
    }
    published_.fetch_add(1, std::memory_order_relaxed);
    tail_.store(tail + 1, std::memory_order_release);
  }
}

void Publisher::WaitBelow(uint64_t max_pending) const {
  while (pending() > max_pending) std::this_thread::sleep_for(std::chrono::microseconds(50));
}

void Publisher::Flush() const { WaitBelow(0); }

}  // namespace ttbot::wire
