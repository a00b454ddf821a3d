#include "prediction/learned_striking_selector.h"

#include <cmath>

namespace ttbot::prediction {

bool LearnedStrikingSelector::Select(const StrikingPointSet& set, StrikingPoint* out) {
  if (set.size == 0) return false;
  db_.EvaluateSet(set, estimates_.data());
  rng_.Normals(normals_.data(), set.size);  // one standard normal per h, in H's order
  // Eq. (7) over the points the arm can still reach in time (H is in increasing t); all of them
  // when none can be. Every point is drawn for, so the RNG stream does not depend on the bound.
  int first = 0;
  while (first < set.size && set.points[first].t < set.t_reachable) ++first;
  if (first == set.size) first = 0;
  StrikingChoice best;
  for (int j = first; j < set.size; ++j) {
    const StrikingEstimate& e = estimates_[j];
    const double r = e.mu + std::sqrt(e.var) * normals_[j];  // eq. (2)
    if (best.index < 0 || r > best.draw) {  // eq. (7); strictly greater: ties keep the earliest
      best.index = j;
      best.estimate = e;
      best.draw = r;
    }
  }
  choice_ = best;
  *out = set.points[best.index];
  return true;
}

}  // namespace ttbot::prediction
