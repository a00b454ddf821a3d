#pragma once
// Marks the code that runs inside a realtime tick. Tests interpose malloc/new, mutexes, sleeps
// and socket writes and count the calls made while InTick() is true: there must be none.

namespace ttbot::rt {

bool InTick();

class TickScope {
 public:
  TickScope();
  ~TickScope();
  TickScope(const TickScope&) = delete;
  TickScope& operator=(const TickScope&) = delete;
};

}  // namespace ttbot::rt
