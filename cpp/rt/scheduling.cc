#include "rt/scheduling.h"

#include <dirent.h>
#include <sched.h>
#include <sys/mman.h>
#include <sys/syscall.h>
#include <unistd.h>

#include <cstdio>
#include <cstdlib>

namespace ttbot::rt {

bool ApplySchedulingPolicy(const char* who, bool lock_memory, int rt_priority, int cpu) {
  const bool locked = lock_memory && mlockall(MCL_CURRENT | MCL_FUTURE) == 0;
  if (lock_memory && !locked) std::fprintf(stderr, "%s: mlockall not permitted; page faults may delay ticks\n", who);
  if (rt_priority > 0) {
    sched_param p{};
    p.sched_priority = rt_priority;
    if (sched_setscheduler(0, SCHED_FIFO, &p) != 0)
      std::fprintf(stderr, "%s: SCHED_FIFO %d not permitted; normal scheduling\n", who, rt_priority);
  }
  if (cpu >= 0) {
    cpu_set_t set;
    CPU_ZERO(&set);
    CPU_SET(cpu, &set);
    if (sched_setaffinity(0, sizeof(set), &set) != 0) std::fprintf(stderr, "%s: cannot pin to CPU %d\n", who, cpu);
  }
  return locked;
}

int MoveOtherThreadsOff(const char* who, int cpu) {
  if (cpu < 0 || cpu >= CPU_SETSIZE) return 0;
  const pid_t self = static_cast<pid_t>(syscall(SYS_gettid));
  DIR* dir = opendir("/proc/self/task");
  if (dir == nullptr) {
    std::fprintf(stderr, "%s: cannot list /proc/self/task; other threads may share CPU %d\n", who, cpu);
    return 0;
  }
  int moved = 0;
  while (const dirent* e = readdir(dir)) {
    const pid_t tid = static_cast<pid_t>(std::atoi(e->d_name));
    if (tid <= 0 || tid == self) continue;
    cpu_set_t set;
    if (sched_getaffinity(tid, sizeof(set), &set) != 0 || !CPU_ISSET(cpu, &set)) continue;  // gone, or already off
    CPU_CLR(cpu, &set);
    if (CPU_COUNT(&set) == 0) continue;  // nowhere else to go
    if (sched_setaffinity(tid, sizeof(set), &set) == 0)
      ++moved;
    else
      std::fprintf(stderr, "%s: cannot move thread %d off CPU %d\n", who, static_cast<int>(tid), cpu);
  }
  closedir(dir);
  return moved;
}

}  // namespace ttbot::rt
