#pragma once
// The lock that keeps the ticks of an executive's two threads (rt/executive.h: a task on its own
// thread) from overlapping, so that the robot and the world they share see one tick at a time, as
// on one thread. It is a priority-inheritance mutex taken by spinning first:
//  - uncontended, Lock and Unlock are one atomic each (glibc's PI mutex: no system call);
//  - contended, Lock spins on try-lock for up to spin_ns. With the two threads on different CPUs
//    (executive.cpu) the holder's tick ends within that (physics 14 us, a replan ~0.2 ms) and the
//    waiter never sleeps, so it is not woken a wake-up latency late;
//  - past spin_ns it blocks in the kernel, which lends the holder the waiter's priority. On one
//    CPU that is what lets a lower-priority holder finish its tick at all.
// Lock returns how long it waited.

#include <pthread.h>

#include <cstdint>

namespace ttbot::rt {

class TickLock {
 public:
  explicit TickLock(int64_t spin_ns = 300000);
  ~TickLock();
  TickLock(const TickLock&) = delete;
  TickLock& operator=(const TickLock&) = delete;

  /// Returns the nanoseconds it waited for the lock (0 when it was free).
  int64_t Lock();
  void Unlock();

 private:
  pthread_mutex_t mutex_;
  int64_t spin_ns_;
};

}  // namespace ttbot::rt
