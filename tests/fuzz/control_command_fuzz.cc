// TT_CONTROL as the robot receives it: the bytes are published on an in-process LCM (memq://)
// to one wire::CommandListener, which decodes and acts on them on its own thread as in a run.
//
// Each input is followed by an empty sentinel message, and the target waits until the listener
// has begun the sentinel: it handles messages one at a time, so by then the input is handled to
// the end, and a crash is charged to the input that caused it.

#include <lcm/lcm.h>

#include <cstdint>
#include <cstdlib>
#include <thread>

#include "wire/channels.h"
#include "wire/command_listener.h"

namespace {

struct Fixture {
  lcm_t* lcm = lcm_create("memq://");
  ttbot::wire::CommandListener listener{lcm};
};

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, std::size_t size) {
  static Fixture* f = new Fixture;  // never destroyed: its thread runs until the process exits
  const int64_t before = f->listener.stats().received();
  static const uint8_t kSentinel = 0;
  if (lcm_publish(f->lcm, ttbot::wire::kControl, data, static_cast<unsigned>(size)) != 0 ||
      lcm_publish(f->lcm, ttbot::wire::kControl, &kSentinel, 0) != 0)
    std::abort();
  while (f->listener.stats().received() < before + 2) std::this_thread::yield();
  return 0;
}
