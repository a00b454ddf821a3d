#pragma once
// A fixed-capacity single-producer / single-consumer ring of trivially copyable records: one
// thread pushes, another pops, neither locks, blocks or allocates (the capacity is allocated
// once, in the constructor). Push fails when the ring is full; the caller counts the loss.

#include <atomic>
#include <cstdint>
#include <type_traits>
#include <vector>

namespace ttbot::common {

template <class T>
class SpscRing {
  static_assert(std::is_trivially_copyable_v<T>, "SpscRing holds trivially copyable records");

 public:
  explicit SpscRing(std::size_t capacity) : slots_(capacity) {}

  /// Producer thread. False (nothing stored) when full.
  bool Push(const T& v) {
    const uint64_t head = head_.load(std::memory_order_relaxed);
    if (head - tail_.load(std::memory_order_acquire) >= slots_.size()) return false;
    slots_[head % slots_.size()] = v;
    head_.store(head + 1, std::memory_order_release);
    return true;
  }
  /// Consumer thread. False when empty.
  bool Pop(T* out) {
    const uint64_t tail = tail_.load(std::memory_order_relaxed);
    if (tail == head_.load(std::memory_order_acquire)) return false;
    *out = slots_[tail % slots_.size()];
    tail_.store(tail + 1, std::memory_order_release);
    return true;
  }
  std::size_t capacity() const { return slots_.size(); }

 private:
  std::vector<T> slots_;
  std::atomic<uint64_t> head_{0};
  std::atomic<uint64_t> tail_{0};
};

}  // namespace ttbot::common
