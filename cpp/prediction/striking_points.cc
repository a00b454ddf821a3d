#include "prediction/striking_points.h"

#include <cmath>
#include <limits>

namespace ttbot::prediction {
namespace {

StrikingPoint ToPoint(const BallSample& s) { return StrikingPoint{s.t, s.pos, s.vel, s.spin}; }

}  // namespace

void BuildStrikingPointSet(const FlightPrediction& p, const PredictionConfig& config, double t_now,
                           StrikingPointSet* out) {
  out->Clear();
  out->plane_x = config.hitting_plane_x;
  if (!p.valid) return;
  const TableBounce& bounce = p.bounces[p.robot_bounce];
  const double t_b = bounce.in.t;
  const double t_react = t_now + config.min_reaction_time;
  const double t_hi = p.robot_bounce + 1 < p.n_bounces ? p.bounces[p.robot_bounce + 1].in.t
                                                       : std::numeric_limits<double>::infinity();
  // Eq. 1 is strict at the bounce: a sample on the bounce instant is the ball on the table.
  auto qualifies = [&](const BallSample& s) {
    return s.t > t_b && s.t >= t_react && s.t < t_hi && config.workspace.Contains(s.pos);
  };
  // valid implies crossed_plane; the crossing is merged into the time-ordered samples.
  bool crossing_pending = qualifies(p.crossing);
  for (int i = bounce.next_sample; i < p.n_samples; ++i) {
    const BallSample& s = p.samples[i];
    if (s.t >= t_hi) break;
    if (crossing_pending && p.crossing.t <= s.t) {
      out->plane_crossing_index = out->Push(ToPoint(p.crossing));
      crossing_pending = false;
      if (p.crossing.t == s.t) continue;  // the sample is the crossing itself
    }
    if (qualifies(s)) out->Push(ToPoint(s));
  }
  if (crossing_pending) out->plane_crossing_index = out->Push(ToPoint(p.crossing));
}

bool VirtualPlaneSelector::Select(const StrikingPointSet& set, StrikingPoint* out) {
  if (set.size == 0) return false;
  if (set.plane_crossing_index >= 0) {
    *out = set.points[set.plane_crossing_index];
    return true;
  }
  int best = 0;
  double best_d = std::abs(set.points[0].pos.x() - set.plane_x);
  for (int i = 1; i < set.size; ++i) {
    const double d = std::abs(set.points[i].pos.x() - set.plane_x);
    if (d < best_d) best = i, best_d = d;
  }
  *out = set.points[best];
  return true;
}

}  // namespace ttbot::prediction
