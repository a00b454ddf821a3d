#include "common/tick_scope.h"

namespace ttbot::common {
namespace {
thread_local bool g_in_tick = false;
thread_local bool g_in_lock_step_wait = false;
}  // namespace
bool InTick() { return g_in_tick; }
TickScope::TickScope() { g_in_tick = true; }
TickScope::~TickScope() { g_in_tick = false; }
bool InLockStepWait() { return g_in_lock_step_wait; }
LockStepWait::LockStepWait() { g_in_lock_step_wait = true; }
LockStepWait::~LockStepWait() { g_in_lock_step_wait = false; }
}  // namespace ttbot::common

// C linkage for the realtime-safety test's interposers, which are written in C.
extern "C" int ttbot_rt_in_tick(void) { return ttbot::common::InTick() ? 1 : 0; }
extern "C" int ttbot_rt_in_lock_step_wait(void) { return ttbot::common::InLockStepWait() ? 1 : 0; }
