// TT_MODEL_STRIKING (and a strike.striking_model file): DecodeStrikingModel and the learned selector built from it (rt/striking_kind.h).
// The bytes are a message as received on the kind's channel; fuzz_kinds.h lets a message whose
// only fault is its checksum reach the field checks and the construction.

#include <ttbot_msgs/model_status_t.hpp>
#include <ttbot_msgs/striking_model_t.hpp>

#include "fuzz_kinds.h"
#include "wire/striking_model_message.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, std::size_t size) {
  static const ttbot::wire::ModelKind kind = ttbot::fuzz::RobotModelKind(ttbot_msgs::model_status_t::KIND_STRIKING);
  ttbot::fuzz::BuildFixingChecksum<ttbot_msgs::striking_model_t>(kind, data, size, ttbot::wire::StrikingModelChecksum);
  return 0;
}
