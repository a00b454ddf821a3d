#pragma once
// The set H of prospective striking points and the choice of one of them.
//
// H (the striking-point paper, Huang et al. IROS 2015, eq. 1) is the set of h = (p, v, t) on the
// predicted trajectory where the racket could meet the ball:
//   H = { (p(t), v(t), t) : t_b < t < t_b2,  t ≥ t_now + min_reaction_time,  p(t) ∈ W }
// with t_b the bounce on the robot's half (FlightPrediction::robot_bounce), t_b2 the next
// bounce if there is one, W the workspace (PredictionConfig::workspace). Its elements are the
// prediction's samples (every dt) plus the exact hitting-plane crossing when that satisfies the
// same conditions, in increasing t. H is empty unless the prediction is a valid incoming ball.
// Fixed capacity, no allocation; the velocity v is the ball's incoming velocity.
//
// Selection, behind StrikingPointSelector:
// - VirtualPlaneSelector (the anticipation paper's virtual hitting plane): h at the crossing of
//   x = x_h when that crossing is in H; otherwise the h ∈ H closest to the plane,
//   argmin |p_x − x_h| (earliest on ties), so that a ball that crosses the plane above, below
//   or beside the workspace, or too soon, is still struck where it is nearest to the plane;
//   nothing when H is empty.
// - The learned selector of the striking-point paper (a later issue) implements the same
//   interface: its database, kernel and random draws live in the implementing object; Select
//   gets only H and must not allocate either.

#include <array>
#include <limits>

#include "prediction/ball_trajectory.h"
#include "prediction/stroke_outcome.h"
#include "prediction/flight_predictor.h"

namespace ttbot::prediction {

struct StrikingPointSet {
  static constexpr int kCapacity = 256;  // 0.5 s of 2 ms samples inside the workspace

  std::array<StrikingPoint, kCapacity> points;  ///< H, increasing t
  int size = 0;
  bool truncated = false;     ///< more points qualified than kCapacity (the latest were dropped)
  double plane_x = 0.0;       ///< x_h [m] of the prediction
  /// Index in `points` of the exact hitting-plane crossing, or −1 when it is not in H.
  int plane_crossing_index = -1;
  /// The earliest striking time the arm can still reach (the strike planner's
  /// StrokeSequencer::EarliestReachableHit; −∞: no bound). The learned selector chooses among
  /// the points from there on; the virtual plane keeps to its plane.
  double t_reachable = -std::numeric_limits<double>::infinity();

  void Clear() {
    size = 0;
    truncated = false;
    plane_crossing_index = -1;
    t_reachable = -std::numeric_limits<double>::infinity();
  }
  /// Appends (dropping and flagging beyond kCapacity); returns the index or −1.
  int Push(const StrikingPoint& h) {
    if (size == kCapacity) {
      truncated = true;
      return -1;
    }
    points[size] = h;
    return size++;
  }
};

/// Builds H (eq. 1, above) from `prediction` made with `config`; `t_now` [s] is the current
/// time on the ball state's clock. Overwrites `*out`; allocation-free.
void BuildStrikingPointSet(const FlightPrediction& prediction, const PredictionConfig& config, double t_now,
                           StrikingPointSet* out);

/// What was behind a selection (strike_plan_t's selector_* fields): a learned selector's estimate
/// and winning draw.
struct SelectionDetail {
  double mu = 0.0, confidence = 0.0, var = 0.0, draw = 0.0;
};

class StrikingPointSelector {
 public:
  virtual ~StrikingPointSelector() = default;
  /// The last Select's detail; false for a selector without one (the virtual plane).
  virtual bool Detail(SelectionDetail*) const { return false; }
  /// Chooses one h from `set` into `*out`; false (and `*out` untouched) when there is none.
  /// Called in the realtime loop: must not allocate or block.
  virtual bool Select(const StrikingPointSet& set, StrikingPoint* out) = 0;
  /// The outcome hook: how a stroke the robot struck ended (a learning selector updates here).
  /// Called between ticks' work in the loop thread; must not block.
  virtual void OnOutcome(const StrokeOutcomeReport&) {}
};

/// The virtual-hitting-plane heuristic (see the file comment).
class VirtualPlaneSelector final : public StrikingPointSelector {
 public:
  bool Select(const StrikingPointSet& set, StrikingPoint* out) override;
};

}  // namespace ttbot::prediction
