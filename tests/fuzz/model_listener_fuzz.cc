// Every model channel as the robot receives it: one wire::ModelListener with the robot's four
// kinds on an in-process LCM (memq://), so the listener's own checks — size bound, header,
// fingerprint, kind, version — run before each kind's build. The first byte picks the channel,
// the rest is the message.
//
// The listener remembers the newest version it accepted, so a message's fate would depend on the
// inputs before it; the target writes a strictly increasing version into each message (bytes
// 17..24, model_header.h) to keep every input's handling its own. Its own test covers "not newer".

#include <lcm/lcm.h>

#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <thread>
#include <vector>

#include "fuzz_kinds.h"

namespace {

struct Fixture {
  std::FILE* quiet = std::fopen("/dev/null", "w");  // the refusals' stderr lines
  ttbot::wire::ModelListener listener{"memq://", ttbot::fuzz::RobotModelKinds(), quiet};
  int64_t version = 0;
};

void PutInt64(uint8_t* at, int64_t v) {
  for (int k = 7; k >= 0; --k, v = static_cast<int64_t>(static_cast<uint64_t>(v) >> 8)) at[k] = static_cast<uint8_t>(v);
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, std::size_t size) {
  static Fixture* f = new Fixture;  // never destroyed: its thread runs until the process exits
  if (size < 1) return 0;
  const int k = data[0] % f->listener.num_kinds();
  std::vector<uint8_t> msg(data + 1, data + size);
  if (msg.size() >= 25) PutInt64(msg.data() + 17, ++f->version);
  const int64_t before = f->listener.handled(k);
  if (lcm_publish(f->listener.lcm(), f->listener.kind(k).channel, msg.data(), static_cast<unsigned>(msg.size())) != 0)
    std::abort();
  while (f->listener.handled(k) < before + 1) std::this_thread::yield();
  // What the loop does between ticks: take a built model and hand it back (freed on the listener's thread).
  if (ttbot::wire::BuiltModel* m = f->listener.Take(k)) f->listener.Retire(k, m, m->version);
  return 0;
}
