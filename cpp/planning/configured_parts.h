#pragma once
// The preparation policy and striking-point selector that a StrikeConfig names (strike.policy,
// strike.pose, strike.react_after_s): built at the program's edge (rt/, tools, tests) and injected
// into the robot, which never builds them itself. A learned policy is built from its model, which
// the edge loads (strike.policy_model, wire/policy_model_message.h); pushed ones arrive as models.

#include <cstdint>
#include <memory>
#include <stdexcept>

#include "decision/lspi_policy.h"
#include "decision/preparation_policy.h"
#include "planning/strike_planner.h"
#include "prediction/learned_striking_selector.h"
#include "prediction/striking_points.h"

namespace ttbot::planning {

/// `learned`, `seed`: the model and exploration seed of strike.policy learned (else unused).
/// Throws std::invalid_argument for a learned policy without a model, or a model LspiPolicy refuses.
inline std::unique_ptr<decision::PreparationPolicy> MakeConfiguredPolicy(
    const StrikeConfig& c, const decision::LspiPolicyModel* learned = nullptr, uint64_t seed = 0) {
  if (c.policy == PolicyKind::kOracle) return std::make_unique<decision::OraclePolicy>(c.regions, c.react_after_s);
  if (c.policy == PolicyKind::kLearned) {
    if (!learned) throw std::invalid_argument("strike.policy learned needs its model (strike.policy_model)");
    return std::make_unique<decision::LspiPolicy>(*learned, seed);
  }
  return std::make_unique<decision::FixedPosePolicy>(c.pose, c.react_after_s);
}

/// `seed`: the learned selector's draws (eq. 2).
inline std::unique_ptr<prediction::StrikingPointSelector> MakeConfiguredSelector(const StrikeConfig& c,
                                                                                uint64_t seed = 0) {
  if (c.selector == SelectorKind::kLearned)
    return std::make_unique<prediction::LearnedStrikingSelector>(c.striking.Database(), seed);
  return std::make_unique<prediction::VirtualPlaneSelector>();
}

/// A planner with the parts its config names.
inline std::unique_ptr<StrikePlanner> MakeConfiguredPlanner(const StrikeConfig& c, const models::WamConfig& wam,
                                                            const models::TableConfig& table,
                                                            const models::RacketGeometry& racket) {
  return std::make_unique<StrikePlanner>(c, wam, table, racket, MakeConfiguredPolicy(c), MakeConfiguredSelector(c));
}

}  // namespace ttbot::planning
