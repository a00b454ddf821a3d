#include "rt/scheduling.h"

#include <sched.h>
#include <sys/mman.h>

#include <cstdio>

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

}  // namespace ttbot::rt
