#include "rt/tick_scope.h"

namespace ttbot::rt {
namespace {
thread_local bool g_in_tick = false;
}
bool InTick() { return g_in_tick; }
TickScope::TickScope() { g_in_tick = true; }
TickScope::~TickScope() { g_in_tick = false; }
}  // namespace ttbot::rt

// C linkage for the realtime-safety test's interposers, which are written in C.
extern "C" int ttbot_rt_in_tick(void) { return ttbot::rt::InTick() ? 1 : 0; }
