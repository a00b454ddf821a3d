// The tick lock of an executive's two threads (rt/tick_lock.h): mutual exclusion, the wait it
// reports, and that a holder past the spin is still waited for (the blocking path).
#include "rt/tick_lock.h"

#include <gtest/gtest.h>

#include <atomic>
#include <thread>

#include "rt/clock.h"

namespace ttbot::rt {
namespace {

void BusyFor(int64_t ns) {
  const int64_t until = MonotonicNowNs() + ns;
  while (MonotonicNowNs() < until) {
  }
}

TEST(TickLock, AFreeLockIsTakenWithoutWaiting) {
  TickLock lock;
  EXPECT_EQ(lock.Lock(), 0);
  lock.Unlock();
  EXPECT_EQ(lock.Lock(), 0);
  lock.Unlock();
}

// Held by another thread for 20 ms after this one is about to take it, longer than the 0.3 ms
// spin: Lock spins, then blocks, and returns once the holder lets go, with the wait it took. (The
// hold counts from "about to", so a preemption between the two threads' steps cannot let the
// holder finish before Lock is called.)
TEST(TickLock, WaitsForTheHolderPastItsSpinAndReportsTheWait) {
  TickLock lock(300000);
  std::atomic<bool> held{false}, about_to_lock{false};
  std::atomic<int64_t> released_at{0};
  std::thread holder([&] {
    lock.Lock();
    held = true;
    while (!about_to_lock) {
    }
    BusyFor(20000000);
    released_at = MonotonicNowNs();
    lock.Unlock();
  });
  while (!held) {
  }
  about_to_lock = true;
  const int64_t t0 = MonotonicNowNs();
  const int64_t waited = lock.Lock();
  const int64_t t1 = MonotonicNowNs();
  lock.Unlock();
  holder.join();
  EXPECT_GE(t1, released_at.load());  // it did not get in while held
  EXPECT_GT(waited, 1000000);          // most of the 20 ms: the holder had just started
  EXPECT_LE(waited, t1 - t0);
}

// Two threads each take it 2000 times around a non-atomic increment: none is lost.
TEST(TickLock, TwoThreadsNeverHoldItAtOnce) {
  TickLock lock(1000);
  int64_t counter = 0;  // guarded by the lock only
  std::atomic<int> inside{0};
  std::atomic<bool> overlap{false};
  auto work = [&] {
    for (int i = 0; i < 2000; ++i) {
      lock.Lock();
      if (++inside > 1) overlap = true;
      const int64_t c = counter;
      BusyFor(200);
      counter = c + 1;
      --inside;
      lock.Unlock();
    }
  };
  std::thread a(work), b(work);
  a.join();
  b.join();
  EXPECT_FALSE(overlap.load());
  EXPECT_EQ(counter, 4000);
}

}  // namespace
}  // namespace ttbot::rt
