#pragma once
// The realtime loop's scheduling, applied to the calling thread before it runs the executive:
// mlockall (no page faults in a tick), SCHED_FIFO at a priority, a CPU. ttbot-rt (rt/system.cc)
// and ttbot-bare-loop (app/ttbot_bare_loop_main.cc, its reference on the same host) share it, so
// the two are scheduled alike. What is not permitted is said on stderr under `who` and skipped.

namespace ttbot::rt {

/// lock_memory: mlockall(MCL_CURRENT | MCL_FUTURE); rt_priority > 0: SCHED_FIFO at it; cpu >= 0:
/// pinned there. Returns whether the memory is locked.
bool ApplySchedulingPolicy(const char* who, bool lock_memory, int rt_priority, int cpu);

/// Gives the calling thread's CPU `cpu` to it alone: every other thread of this process (ttbot-rt's
/// camera rendering, vision, publisher and listeners, all started before the loop) gets its CPU
/// set minus `cpu`. A thread allowed nothing else (a one-CPU machine, or a mask of only `cpu`)
/// keeps its set. Threads started later inherit their creator's set. Returns how many moved;
/// what cannot be done is said on stderr under `who`.
int MoveOtherThreadsOff(const char* who, int cpu);

}  // namespace ttbot::rt
