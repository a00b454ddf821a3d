#pragma once
// The striking-point database pushed over LCM (wire/model_listener.h): msgs/striking_model_t.lcm
// on TT_MODEL_STRIKING. Its build function, on the listener thread: decode and validate
// (wire/striking_model_message.h), then construct the learned selector with that database
// (arrays sized U_N, entries copied) and its own seeded draw stream — everything the swap needs,
// so that the racket tick only exchanges the planner's selector pointer with the built one
// (rt/live_models.h). A push replaces whichever selector runs (a virtual plane too).

#include <cstdint>
#include <memory>

#include "planning/strike_planner.h"
#include "prediction/striking_points.h"
#include "wire/model_listener.h"

namespace ttbot::rt {

/// What the loop swaps in: the selector, built.
struct StrikingBuild : wire::BuiltModel {
  std::unique_ptr<prediction::StrikingPointSelector> selector;
};

/// The draw stream's seed (eq. 2) of the selector of database `version` (0: the one at start).
uint64_t StrikingSeed(uint64_t run_seed, int64_t version);

/// The registration of the kind (name "striking"); `run_seed`: the run's (StrikingSeed).
wire::ModelKind StrikingModelKind(uint64_t run_seed);

/// The selector at start: the one strike.selector names; with `learned`, its database from
/// strike.striking_model if set (version 0), else empty. Throws common::ConfigError naming the key.
std::unique_ptr<prediction::StrikingPointSelector> StartSelector(const planning::StrikeConfig& c, uint64_t run_seed);

}  // namespace ttbot::rt
