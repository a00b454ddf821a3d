#include "rt/tick_scope.h"

namespace ttbot::rt {
namespace {
thread_local bool g_in_tick = false;
}
bool InTick() { return g_in_tick; }
TickScope::TickScope() { g_in_tick = true; }
TickScope::~TickScope() { g_in_tick = false; }
}  // namespace ttbot::rt
