#include "rt/racket_tracker_kind.h"

#include <ttbot_msgs/model_status_t.hpp>
#include <ttbot_msgs/racket_tracker_model_t.hpp>

#include "wire/channels.h"
#include "wire/racket_tracker_model_message.h"

namespace ttbot::rt {

wire::ModelKind RacketTrackerKind(const std::vector<models::CameraConfig>& cameras, bool trackers_run) {
  wire::ModelKind k;
  k.name = "racket_tracker";
  k.channel = wire::kModelRacketTracker;
  k.kind = ttbot_msgs::model_status_t::KIND_RACKET_TRACKER;
  k.fingerprint = static_cast<uint64_t>(ttbot_msgs::racket_tracker_model_t::getHash());
  k.max_bytes = wire::RacketTrackerModelMaxBytes();
  k.initial_version = 0;  // the model file loaded at start
  k.build = [cameras, trackers_run](const uint8_t* data, std::size_t size, const wire::ModelHeader&,
                                    std::string* reason) -> std::unique_ptr<wire::BuiltModel> {
    perception::RacketTrackerModel model;
    if (!wire::DecodeRacketTrackerModel(data, size, &model, reason)) return nullptr;
    if (!trackers_run) {
      *reason = "unused: no CRF tracker runs (perception.racket.source is not \"images\")";
      return nullptr;
    }
    auto built = std::make_unique<RacketTrackerBuild>();
    for (const models::CameraConfig& c : cameras)
      built->trackers.push_back(std::make_unique<perception::RacketCrfTracker>(model, c.width, c.height));
    return built;
  };
  return k;
}

}  // namespace ttbot::rt
