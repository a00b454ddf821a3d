// rt/scheduling.h: MoveOtherThreadsOff leaves the calling thread its CPU and moves every other
// thread of the process off it, but never strands a thread with nowhere to run.
#include "rt/scheduling.h"

#include <gtest/gtest.h>
#include <sched.h>
#include <sys/syscall.h>
#include <unistd.h>

#include <atomic>
#include <condition_variable>
#include <mutex>
#include <thread>

namespace ttbot::rt {
namespace {

cpu_set_t AffinityOf(pid_t tid) {
  cpu_set_t set;
  CPU_ZERO(&set);
  EXPECT_EQ(sched_getaffinity(tid, sizeof(set), &set), 0);
  return set;
}

// A thread that reports its id and waits until released.
struct Parked {
  std::mutex m;
  std::condition_variable cv;
  bool release = false;
  std::atomic<pid_t> tid{0};
  std::thread thread{[this] {
    tid = static_cast<pid_t>(syscall(SYS_gettid));
    std::unique_lock<std::mutex> lock(m);
    cv.wait(lock, [this] { return release; });
  }};
  ~Parked() {
    {
      std::lock_guard<std::mutex> lock(m);
      release = true;
    }
    cv.notify_all();
    thread.join();
  }
  pid_t Id() {
    while (tid.load() == 0) std::this_thread::yield();
    return tid.load();
  }
};

TEST(Scheduling, OtherThreadsLeaveThePinnedCpu) {
  const cpu_set_t original = AffinityOf(0);
  if (CPU_COUNT(&original) < 2) {
    // One CPU: a thread must keep somewhere to run, so nothing moves.
    Parked other;
    const pid_t tid = other.Id();
    int only = 0;
    while (!CPU_ISSET(only, &original)) ++only;
    EXPECT_EQ(MoveOtherThreadsOff("test", only), 0);
    const cpu_set_t set = AffinityOf(tid);
    EXPECT_TRUE(CPU_ISSET(only, &set));
    return;
  }
  int loop_cpu = 0;
  while (!CPU_ISSET(loop_cpu, &original)) ++loop_cpu;
  Parked a, b;
  const pid_t ta = a.Id(), tb = b.Id();
  cpu_set_t only;
  CPU_ZERO(&only);
  CPU_SET(loop_cpu, &only);
  ASSERT_EQ(sched_setaffinity(0, sizeof(only), &only), 0);  // the "loop": this thread
  EXPECT_GE(MoveOtherThreadsOff("test", loop_cpu), 2);       // a, b (and gtest's, if any)
  for (pid_t tid : {ta, tb}) {
    const cpu_set_t set = AffinityOf(tid);
    EXPECT_FALSE(CPU_ISSET(loop_cpu, &set)) << tid;
    EXPECT_EQ(CPU_COUNT(&set), CPU_COUNT(&original) - 1) << tid;  // every other CPU it had
  }
  const cpu_set_t mine = AffinityOf(0);
  EXPECT_EQ(CPU_COUNT(&mine), 1);
  EXPECT_TRUE(CPU_ISSET(loop_cpu, &mine));
  EXPECT_EQ(MoveOtherThreadsOff("test", loop_cpu), 0);  // already off: nothing more to move
  // A thread allowed only the loop's CPU stays there rather than having nowhere to run.
  ASSERT_EQ(sched_setaffinity(ta, sizeof(only), &only), 0);
  EXPECT_EQ(MoveOtherThreadsOff("test", loop_cpu), 0);
  const cpu_set_t kept = AffinityOf(ta);
  EXPECT_TRUE(CPU_ISSET(loop_cpu, &kept));
  ASSERT_EQ(sched_setaffinity(0, sizeof(original), &original), 0);
}

}  // namespace
}  // namespace ttbot::rt
