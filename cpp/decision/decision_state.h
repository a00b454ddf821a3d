#pragma once
// The decision input as a flat vector: what TT_DECISION carries and what the learning jobs read
// (decision_t.state). Fixed layout, STATE_SIZE = 27 entries:
//
//   0  time since the swing started [s] (0 without one)     1  swing seen (0/1)
//   2  target prediction valid (0/1)   3 mean X [m]   4 mean Z [m]   5 var X [m²]   6 var Z [m²]
//   7  racket seen (0/1)   8–10 racket centre [m]   11–13 normal   14–16 velocity [m/s]   17 confidence
//   18 ball seen (0/1)     19–21 ball position [m]  22–24 ball velocity [m/s]
//   25 time since the incoming ball was first perceived [s] (0 while it was not)
//   26 the arm's movement phase (planning::Phase)
// Actions: 0 wait, 1 forehand, 2 middle, 3 backhand (decision_t.ACTION_*).

#include <cmath>

#include "decision/preparation_policy.h"

namespace ttbot::decision {

inline constexpr int kDecisionStateSize = 27;

inline void DecisionStateVector(const DecisionInput& in, double* out) {
  out[0] = in.has_swing ? in.time_since_swing : 0.0;
  out[1] = in.has_swing;
  out[2] = in.target.valid;
  out[3] = in.target.mean_x;
  out[4] = in.target.mean_z;
  out[5] = in.target.var_x;
  out[6] = in.target.var_z;
  out[7] = in.has_racket;
  for (int i = 0; i < 3; ++i) {
    out[8 + i] = in.racket_center[i];
    out[11 + i] = in.racket_normal[i];
    out[14 + i] = in.racket_velocity[i];
    out[19 + i] = in.ball_pos[i];
    out[22 + i] = in.ball_vel[i];
  }
  out[17] = in.racket_confidence;
  out[18] = in.has_ball;
  out[25] = std::isfinite(in.flight_start_t) ? in.t - in.flight_start_t : 0.0;
  out[26] = in.phase;
}

/// decision_t.ACTION_* of a decision.
inline int ActionOf(const Decision& d) { return d.move ? static_cast<int>(d.pose) + 1 : 0; }

}  // namespace ttbot::decision
