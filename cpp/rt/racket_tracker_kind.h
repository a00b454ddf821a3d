#pragma once
// The first kind of model pushed over LCM (wire/model_listener.h): the racket CRF tracker's,
// msgs/racket_tracker_model_t.lcm on TT_MODEL_RACKET_TRACKER. Its build function, on the
// listener thread: decode and validate (wire/racket_tracker_model_message.h), then one
// perception::RacketCrfTracker per opponent camera for that camera's image size — everything
// the swap needs, so that robot::RacketTracking::SwapTrackers only exchanges pointers.
//
// With perception.racket.source other than "images" no CRF tracker runs, and every model is
// refused as unused (an accepted model is one in use).

#include <memory>
#include <vector>

#include "perception/racket_crf_tracker.h"
#include "wire/model_listener.h"
#include "models/camera_config.h"

namespace ttbot::rt {

/// What the loop swaps in: one tracker per opponent camera, in the rig's order.
struct RacketTrackerBuild : wire::BuiltModel {
  std::vector<std::unique_ptr<perception::RacketCrfTracker>> trackers;
};

/// The registration of the kind (name "racket_tracker"); `cameras`: the opponent cameras.
wire::ModelKind RacketTrackerKind(const std::vector<models::CameraConfig>& cameras, bool trackers_run);

}  // namespace ttbot::rt
