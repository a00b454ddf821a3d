#include "rt/gp_kind.h"

#include <stdexcept>

#include <ttbot_msgs/gp_target_model_t.hpp>
#include <ttbot_msgs/model_status_t.hpp>

#include "prediction/gp_target_predictor.h"
#include "wire/channels.h"
#include "wire/gp_model_message.h"

namespace ttbot::rt {

wire::ModelKind GpKind() {
  wire::ModelKind k;
  k.name = "gp";
  k.channel = wire::kModelGp;
  k.kind = ttbot_msgs::model_status_t::KIND_GP;
  k.fingerprint = static_cast<uint64_t>(ttbot_msgs::gp_target_model_t::getHash());
  k.max_bytes = wire::GpModelMaxBytes();
  k.initial_version = 0;  // the model loaded at start, if any
  k.build = [](const uint8_t* data, std::size_t size, const wire::ModelHeader&,
               std::string* reason) -> std::unique_ptr<wire::BuiltModel> {
    prediction::GpTargetModel model;
    if (!wire::DecodeGpModel(data, size, &model, reason)) return nullptr;
    auto built = std::make_unique<GpBuild>();
    try {
      built->predictor = std::make_unique<prediction::GpTargetPredictor>(model);
    } catch (const std::invalid_argument& e) {
      *reason = std::string("invalid model: ") + e.what();
      return nullptr;
    }
    return built;
  };
  return k;
}

}  // namespace ttbot::rt
