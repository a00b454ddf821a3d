// TT_CONTROL as the robot receives it: the bytes are published on an in-process LCM (memq://)
// to one wire::CommandListener, which decodes and acts on them on its own thread as in a run,
// with the default security (SHUTDOWN and RESET signed) and a key, so that the signature trailer
// (wire/message_auth.h: its parse, the MAC, the counters) is fuzzed too; the seeds hold signed
// commands (make_seeds.cc, with fuzz::kAuthKey).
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
#include "fuzz_kinds.h"

namespace {

ttbot::wire::AuthPolicy Policy() {
  ttbot::wire::AuthPolicy p;
  p.key = std::make_shared<ttbot::wire::AuthKey>(ttbot::fuzz::kAuthKey);
  p.sign_models = p.sign_shutdown_reset = true;
  return p;
}

struct Fixture {
  lcm_t* lcm = lcm_create("memq://");
  ttbot::wire::CommandListener listener{lcm, Policy()};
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
