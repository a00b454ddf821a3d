#pragma once
// One piece of work that a tick hands to its own thread and collects at a later tick (the
// simulated cameras' rendering and the per-camera vision: in a real rig that runs in the cameras
// and their drivers, beside the loop, not in it).
//
//   tick k:    Collect the job submitted at tick k−1 (fast clock: wait for it, so that runs stay
//              deterministic; realtime clock: take it only if finished, else it counts as late,
//              stays in flight and is collected at a later tick, and the input that Submit
//              refuses meanwhile is dropped) — then fill the job's input and Submit.
//   worker:    runs work() once per Submit.
// The hand-off is one atomic and a futex. What a tick pays, per clock:
//   Submit             a compare-and-swap and a FUTEX_WAKE system call (which never blocks);
//   Collect(false)     (realtime clock) one atomic load and store: no system call, it never
//                      blocks; an unfinished job counts as late() and stays in flight;
//   Collect(true)      (fast clock) the same if the job is finished; else the tick blocks in
//                      FUTEX_WAIT until the worker is done. That wait is the lock step, by
//                      design: it runs inside an common::LockStepWait scope (common/tick_scope.h) and
//                      counts in waited().
// Nothing allocates or locks a mutex. tests/cpp/rt/realtime_safety_test.cc interposes syscall()
// and holds the loop to this: no blocking call in a realtime-clock tick, and in a fast-clock
// tick none but the marked lock-step waits.

#include <atomic>
#include <cstdint>
#include <functional>
#include <string>
#include <thread>

namespace ttbot::common {

class AsyncStage {
 public:
  /// Starts the worker thread; `work` runs on it, once per Submit.
  AsyncStage(std::string name, std::function<void()> work);
  ~AsyncStage();
  AsyncStage(const AsyncStage&) = delete;
  AsyncStage& operator=(const AsyncStage&) = delete;

  /// Hands the (already filled) input to the worker. False, and nothing happens, while the
  /// previous job is still running or not yet collected.
  bool Submit();
  /// True once the submitted job has finished and was not collected yet; then the job's output
  /// may be read until the next Submit. `wait`: block until it finishes (fast clock; the wait is
  /// a LockStepWait, counted in waited()); else never blocks (realtime clock).
  bool Collect(bool wait);
  /// A job was submitted and not collected yet.
  bool in_flight() const { return state_.load(std::memory_order_acquire) != kIdle; }

  const std::string& name() const { return name_; }
  int64_t submitted() const { return submitted_; }
  int64_t late() const { return late_; }      ///< Collect(false) that found the job unfinished
  int64_t waited() const { return waited_; }  ///< Collect(true) that had to wait for the job

 private:
  enum : int { kIdle = 0, kQueued = 1, kDone = 2, kStop = 3 };
  void Loop();

  std::string name_;
  std::function<void()> work_;
  std::atomic<int> state_{kIdle};  // futex word
  int64_t submitted_ = 0, late_ = 0, waited_ = 0;
  std::thread thread_;
};

}  // namespace ttbot::common
