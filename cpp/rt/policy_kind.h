#pragma once
// The learned reaction policy's model pushed over LCM (wire/model_listener.h):
// msgs/policy_model_t.lcm on TT_MODEL_POLICY. Its build function, on the listener thread: decode
// and validate (wire/policy_model_message.h), then construct the decision::LspiPolicy (buffers
// sized, weights reordered) — everything the swap needs, so that the racket tick only exchanges
// the planner's policy pointer with the built one (rt/live_models.h).

#include <cstdint>
#include <memory>

#include "decision/preparation_policy.h"
#include "wire/model_listener.h"

namespace ttbot::rt {

/// What the loop swaps in: the policy, built.
struct PolicyBuild : wire::BuiltModel {
  std::unique_ptr<decision::PreparationPolicy> policy;
};

/// The exploration Rng's seed of the policy of model `version`: each model gets its own
/// deterministic stream for a given run seed.
uint64_t PolicySeed(uint64_t run_seed, int64_t version);

/// The registration of the kind (name "policy"); `run_seed`: the run's seed (PolicySeed). The
/// policy in use at start, whether the configured one or the file of strike.policy_model, counts
/// as version 0 for the "newer" check.
wire::ModelKind PolicyModelKind(uint64_t run_seed);

}  // namespace ttbot::rt
