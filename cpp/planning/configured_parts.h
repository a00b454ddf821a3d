#pragma once
// The preparation policy and striking-point selector that a StrikeConfig names (strike.policy,
// strike.pose, strike.react_after_s): built at the program's edge (rt/, tools, tests) and injected
// into the robot, which never builds them itself. Learned ones arrive as models instead.

#include <memory>

#include "decision/preparation_policy.h"
#include "planning/strike_planner.h"
#include "prediction/striking_points.h"

namespace ttbot::planning {

inline std::unique_ptr<decision::PreparationPolicy> MakeConfiguredPolicy(const StrikeConfig& c) {
  if (c.policy == PolicyKind::kOracle) return std::make_unique<decision::OraclePolicy>(c.regions, c.react_after_s);
  return std::make_unique<decision::FixedPosePolicy>(c.pose, c.react_after_s);
}

inline std::unique_ptr<prediction::StrikingPointSelector> MakeConfiguredSelector(const StrikeConfig&) {
  return std::make_unique<prediction::VirtualPlaneSelector>();
}

/// A planner with the parts its config names.
inline std::unique_ptr<StrikePlanner> MakeConfiguredPlanner(const StrikeConfig& c, const models::WamConfig& wam,
                                                            const models::TableConfig& table,
                                                            const models::RacketGeometry& racket) {
  return std::make_unique<StrikePlanner>(c, wam, table, racket, MakeConfiguredPolicy(c), MakeConfiguredSelector(c));
}

}  // namespace ttbot::planning
