#pragma once
// Marks the code that runs inside a realtime tick. Tests interpose malloc/new, mutexes, sleeps,
// socket writes and syscall() (futex waits and the other blocking system calls) and count the
// calls made while InTick() is true: there must be none.
//
// The one exception is marked, not hidden: on the fast clock a tick waits by design for work it
// handed to another thread at an earlier tick (AsyncStage::Collect(true): lock step, so that a
// run is deterministic). That wait runs inside a LockStepWait scope, and the tests count the
// blocking calls made in one apart, as lock-step waits. The realtime clock never opens one
// (Collect(false) takes a job only if it is finished), so there a tick has no blocking call at
// all.

namespace ttbot::common {

bool InTick();

class TickScope {
 public:
  TickScope();
  ~TickScope();
  TickScope(const TickScope&) = delete;
  TickScope& operator=(const TickScope&) = delete;
};

/// True inside a LockStepWait on this thread.
bool InLockStepWait();

/// Marks a fast-clock lock-step wait (see above) on this thread.
class LockStepWait {
 public:
  LockStepWait();
  ~LockStepWait();
  LockStepWait(const LockStepWait&) = delete;
  LockStepWait& operator=(const LockStepWait&) = delete;
};

}  // namespace ttbot::common
