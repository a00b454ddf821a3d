#include "common/async_stage.h"

#include <linux/futex.h>
#include <sys/syscall.h>
#include <unistd.h>

#include <climits>

#include "common/tick_scope.h"

namespace ttbot::common {
namespace {

// std::atomic<int> is a plain int in memory on Linux (lock-free, same size), so it can be a futex word.
void FutexWait(std::atomic<int>* word, int expected) {
  syscall(SYS_futex, reinterpret_cast<int*>(word), FUTEX_WAIT_PRIVATE, expected, nullptr, nullptr, 0);
}
void FutexWakeAll(std::atomic<int>* word) {
  syscall(SYS_futex, reinterpret_cast<int*>(word), FUTEX_WAKE_PRIVATE, INT_MAX, nullptr, nullptr, 0);
}

}  // namespace

AsyncStage::AsyncStage(std::string name, std::function<void()> work)
    : name_(std::move(name)), work_(std::move(work)), thread_([this] { Loop(); }) {}

AsyncStage::~AsyncStage() {
  // Let a running job finish, then stop the worker.
  int s = state_.load(std::memory_order_acquire);
  while (s == kQueued) {
    FutexWait(&state_, s);
    s = state_.load(std::memory_order_acquire);
  }
  state_.store(kStop, std::memory_order_release);
  FutexWakeAll(&state_);
  thread_.join();
}

void AsyncStage::Loop() {
  for (;;) {
    int s = state_.load(std::memory_order_acquire);
    if (s == kStop) return;
    if (s != kQueued) {
      FutexWait(&state_, s);
      continue;
    }
    work_();
    state_.store(kDone, std::memory_order_release);
    FutexWakeAll(&state_);  // a waiting Collect (fast clock) or the destructor
  }
}

bool AsyncStage::Submit() {
  int expected = kIdle;
  if (!state_.compare_exchange_strong(expected, kQueued, std::memory_order_acq_rel)) return false;
  ++submitted_;
  FutexWakeAll(&state_);
  return true;
}

bool AsyncStage::Collect(bool wait) {
  int s = state_.load(std::memory_order_acquire);
  if (s == kIdle || s == kStop) return false;
  if (s == kQueued) {
    if (!wait) {
      ++late_;
      return false;
    }
    // The fast clock's lock step: the one blocking call a tick may make, marked as such.
    LockStepWait lock_step;
    ++waited_;
    do {
      FutexWait(&state_, s);
      s = state_.load(std::memory_order_acquire);
    } while (s == kQueued);
  }
  state_.store(kIdle, std::memory_order_release);
  return true;
}

}  // namespace ttbot::common
