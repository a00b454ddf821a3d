#pragma once
// The GP target predictor's model pushed over LCM (wire/model_listener.h):
// msgs/gp_target_model_t.lcm on TT_MODEL_GP. Its build function, on the listener thread: decode
// and validate (wire/gp_model_message.h), then construct the prediction::GpTargetPredictor (its
// whole precomputation, Cholesky factorisations included: a model whose matrices are not
// positive definite is refused here) — everything the swap needs, so that the racket tick only
// exchanges the robot's predictor pointer with the built one (rt/live_models.h).

#include <memory>

#include "prediction/target_predictor.h"
#include "wire/model_listener.h"

namespace ttbot::rt {

/// What the loop swaps in: the predictor, built.
struct GpBuild : wire::BuiltModel {
  std::unique_ptr<prediction::TargetPredictor> predictor;
};

/// The registration of the kind (name "gp"). The model in use at start, whether none or the file
/// of perception.target_model, counts as version 0 for the "newer" check (as every kind's start
/// model does; model_status_t.active_version 0).
wire::ModelKind GpKind();

}  // namespace ttbot::rt
