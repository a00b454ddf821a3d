#pragma once
// What the model fuzz targets share: the robot's own registration of every model kind
// (rt/live_models.cc builds the same four), and a push through a kind's build function — decode,
// validation and construction of what the loop would swap in — as the listener runs it.

#include <cstddef>
#include <cstdint>
#include <exception>
#include <string>
#include <vector>

#include "rt/gp_kind.h"
#include "rt/policy_kind.h"
#include "rt/racket_tracker_kind.h"
#include "rt/striking_kind.h"
#include "rt/system_config.h"
#include "wire/model_fields.h"
#include "wire/model_header.h"
#include "wire/message_auth.h"
#include "wire/model_listener.h"

namespace ttbot::fuzz {

/// The key of the target that checks signatures (control_command_fuzz.cc) and of its signed seeds.
inline const wire::AuthKey kAuthKey = {1,  2,  3,  4,  5,  6,  7,  8,  9,  10, 11, 12, 13, 14, 15, 16,
                                       17, 18, 19, 20, 21, 22, 23, 24, 25, 26, 27, 28, 29, 30, 31, 32};

/// One small opponent camera for the racket tracker kind: a model's trackers are built per
/// camera, at its image size, which with the default rig's three takes about a second under
/// the sanitizers; one camera of 160 x 120 runs the same code (the CRF grid from the model's
/// window and step) in ~15 ms.
inline std::vector<models::CameraConfig> FuzzOpponentCameras() {
  models::CameraConfig c = rt::SystemConfig().world.cameras.opponent_cameras.at(0);
  c.width = 160;
  c.height = 120;
  return {c};
}

/// The four kinds as ttbot-rt registers them (the CRF trackers on, so that a racket tracker
/// model is built and not refused as unused).
inline std::vector<wire::ModelKind> RobotModelKinds() {
  std::vector<wire::ModelKind> kinds;
  kinds.push_back(rt::RacketTrackerKind(FuzzOpponentCameras(), /*trackers_run=*/true));
  kinds.push_back(rt::GpKind());
  kinds.push_back(rt::PolicyModelKind(/*run_seed=*/7));
  kinds.push_back(rt::StrikingModelKind(/*run_seed=*/7));
  return kinds;
}

/// The one of RobotModelKinds() whose model_status_t::KIND_* is `kind`.
inline wire::ModelKind RobotModelKind(int8_t kind) {
  for (wire::ModelKind& k : RobotModelKinds())
    if (k.kind == kind) return k;
  __builtin_trap();  // a kind the robot does not register
}

/// The kind's build of these bytes, as ModelListener::Handle calls it (an exception is a
/// refusal there too). Returns the refusal's reason, "" when built.
inline std::string Build(const wire::ModelKind& kind, const uint8_t* data, std::size_t size) {
  wire::ModelHeader header;
  wire::PeekModelHeader(data, size, &header);  // left zero when too short: the decoder refuses it
  std::string reason;
  try {
    if (kind.build(data, size, header, &reason)) return "";
  } catch (const std::exception& e) {
    reason = std::string("cannot build it: ") + e.what();
  }
  return reason.empty() ? "refused" : reason;
}

/// `refusal(data, size)` ("" when accepted: a kind's Build, or a decoder), and when only the
/// checksum was wrong, once more with the checksum the payload has: a mutation almost never
/// keeps the CRC-32 right, so without this the field checks and the construction after it would
/// see no fuzzed input at all. `Checksum` is the kind's *ModelChecksum. Every decoder's checksum
/// refusal starts with "checksum" and comes after its size checks and an exact decode, so
/// decoding the bytes here allocates only what they hold.
template <class Msg, class Refusal, class Checksum>
void RefuseFixingChecksum(const uint8_t* data, std::size_t size, Refusal refusal, Checksum checksum) {
  if (refusal(data, size).rfind("checksum", 0) != 0) return;
  Msg msg;
  if (msg.decode(data, 0, static_cast<int>(size)) != static_cast<int>(size)) __builtin_trap();  // the decoder said it was exact
  msg.checksum = checksum(msg);
  const std::vector<uint8_t> fixed = wire::EncodeMessage(msg);
  if (refusal(fixed.data(), fixed.size()).rfind("checksum", 0) == 0) __builtin_trap();  // the canonical CRC must pass
}

/// The same through a kind's whole build.
template <class Msg, class Checksum>
void BuildFixingChecksum(const wire::ModelKind& kind, const uint8_t* data, std::size_t size, Checksum checksum) {
  RefuseFixingChecksum<Msg>(data, size, [&](const uint8_t* d, std::size_t n) { return Build(kind, d, n); }, checksum);
}

}  // namespace ttbot::fuzz
