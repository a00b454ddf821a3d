#include "app/bench_auth.h"

#include <memory>
#include <vector>

#include <ttbot_msgs/control_command_t.hpp>
#include <ttbot_msgs/racket_tracker_model_t.hpp>

#include "perception/racket_tracker_model.h"
#include "wire/channels.h"
#include "wire/message_auth.h"
#include "wire/model_fields.h"
#include "wire/racket_tracker_model_message.h"

namespace ttbot::bench {
namespace {

std::shared_ptr<const wire::AuthKey> Key() {
  auto k = std::make_shared<wire::AuthKey>();
  for (int i = 0; i < 32; ++i) (*k)[i] = static_cast<uint8_t>(97 * i + 13);
  return k;
}

std::vector<uint8_t> ControlEncoding() {
  ttbot_msgs::control_command_t c;
  c.utime = 1'700'000'000'000'000;
  c.command = ttbot_msgs::control_command_t::SHUTDOWN;
  return wire::EncodeMessage(c);
}

std::vector<uint8_t> RacketModelEncoding() {
  const auto m = perception::LoadRacketTrackerModel(perception::DefaultRacketTrackerModelPath());
  return wire::EncodeMessage(wire::RacketTrackerModelMessage(m, 1, 0));
}

// Signed copies with rising counters: each is checked as a new message would be (the MAC is
// computed before the counter is compared, so a replayed one, after the first round, costs the same).
Result Verify(const char* name, const char* channel, const std::vector<uint8_t>& encoding, double seconds) {
  const auto key = Key();
  std::vector<std::vector<uint8_t>> signed_messages;
  for (uint64_t c = 1; c <= 256; ++c)
    signed_messages.push_back(wire::SignMessage(*key, channel, c, encoding.data(), encoding.size()));
  wire::AuthPolicy policy;
  policy.key = key;
  wire::MessageVerifier verifier(channel, policy);
  std::size_t k = 0, size = 0;
  Result r = Measure(name, seconds, [&] {
    const auto& m = signed_messages[k++ % signed_messages.size()];
    DoNotOptimize(verifier.Check(m.data(), m.size(), &size));
  });
  r.note = std::to_string(encoding.size()) + " B encoding + " + std::to_string(wire::kAuthTrailerBytes) +
           " B trailer, HMAC-SHA256 (OpenSSL)";
  return r;
}

template <class Msg>
Result Decode(const char* name, const std::vector<uint8_t>& encoding, double seconds) {
  Msg msg;
  Result r = Measure(name, seconds, [&] {
    DoNotOptimize(msg.decode(encoding.data(), 0, static_cast<int>(encoding.size())));
  });
  r.note = std::to_string(encoding.size()) + " B, LCM decode only (the check it is measured beside)";
  return r;
}

}  // namespace

Result BenchDecodeControl(double s) { return Decode<ttbot_msgs::control_command_t>("decode_control", ControlEncoding(), s); }
Result BenchVerifyControl(double s) { return Verify("verify_control", wire::kControl, ControlEncoding(), s); }
Result BenchDecodeRacketModel(double s) {
  return Decode<ttbot_msgs::racket_tracker_model_t>("decode_racket_model", RacketModelEncoding(), s);
}
Result BenchVerifyRacketModel(double s) {
  return Verify("verify_racket_model", wire::kModelRacketTracker, RacketModelEncoding(), s);
}

}  // namespace ttbot::bench
