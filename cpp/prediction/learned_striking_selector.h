#pragma once
// The striking-point paper's selector (Huang et al., IROS 2015, Sec. II-A; ALGORITHMS.md part B):
// for every prospective striking point h ∈ H it estimates the reward from the database
// (striking_database.h: μ(h) eq. 3, c(h) eq. 5, σ²(h) eq. 6), draws
//
//   R_j ~ N(μ(h_j), σ²(h_j))                                                          (eq. 2)
//
// from its own seeded RNG (common/random.h), and strikes at h_k with R_k ≥ R_m for all m (eq. 7).
// The argmax runs over the points of H the arm can still reach in time (t ≥ H's t_reachable, the
// strike planner's StrokeSequencer::EarliestReachableHit: the preparation's end plus the shortest
// hitting movement), over all of H when none can be: H is "the part of the predicted trajectory
// inside the robot's workspace" (eq. 1), and a point the arm cannot get to in time is not.
// Ties (equal draws, e.g. σ² = 0 and equal μ) go to the earliest h. The choice and what was behind
// it (index, μ, σ², the draw) are kept for TT_STRIKE_PLAN (last_choice()). Allocation-free.
//
// Named by strike.selector learned (planning/configured_parts.h, rt/striking_kind.h), starting
// empty or from strike.striking_model; a database pushed on TT_MODEL_STRIKING replaces the whole
// selector (rt/striking_kind.h), and python/ttbot/striking/ learns it. It draws at every replan
// (each ball state; the paper does not say how often), so the struck h is the last plan's before
// the hitting movement freezes; with a full database (N = U_N) σ² = 0 and the choice is the
// argmax of μ, stable from one replan to the next.

#include <array>
#include <cstdint>

#include "common/random.h"
#include "prediction/striking_database.h"
#include "prediction/striking_points.h"

namespace ttbot::prediction {

struct StrikingChoice {
  int index = -1;  ///< into H
  StrikingEstimate estimate;
  double draw = 0.0;  ///< R_k
};

class LearnedStrikingSelector final : public StrikingPointSelector {
 public:
  LearnedStrikingSelector(const StrikingDatabaseConfig& config, uint64_t seed) : db_(config), rng_(seed) {}

  bool Select(const StrikingPointSet& set, StrikingPoint* out) override;
  bool Detail(SelectionDetail* d) const override {
    if (choice_.index < 0) return false;
    *d = {choice_.estimate.mu, choice_.estimate.confidence, choice_.estimate.var, choice_.draw};
    return true;
  }

  StrikingDatabase& database() { return db_; }
  const StrikingDatabase& database() const { return db_; }
  const StrikingChoice& last_choice() const { return choice_; }

 private:
  StrikingDatabase db_;
  common::Rng rng_;
  StrikingChoice choice_;
  std::array<StrikingEstimate, StrikingPointSet::kCapacity> estimates_;  // of the last H
  std::array<double, StrikingPointSet::kCapacity> normals_;             // its draws' standard normals
};

}  // namespace ttbot::prediction
