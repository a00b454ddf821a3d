#include "models/ball_flight.h"

namespace ttbot::models {

void FlightStepRk4(const BallCoefficients& c, double dt, BallState* s) {
  const Eigen::Vector3d& w = s->spin;
  const Eigen::Vector3d v1 = s->vel;
  const Eigen::Vector3d a1 = BallAcceleration(v1, w, c);
  const Eigen::Vector3d v2 = v1 + 0.5 * dt * a1;
  const Eigen::Vector3d a2 = BallAcceleration(v2, w, c);
  const Eigen::Vector3d v3 = v1 + 0.5 * dt * a2;
  const Eigen::Vector3d a3 = BallAcceleration(v3, w, c);
  const Eigen::Vector3d v4 = v1 + dt * a3;
  const Eigen::Vector3d a4 = BallAcceleration(v4, w, c);
  s->pos += (dt / 6.0) * (v1 + 2.0 * v2 + 2.0 * v3 + v4);
  s->vel += (dt / 6.0) * (a1 + 2.0 * a2 + 2.0 * a3 + a4);
}

void IntegrateFlight(const BallCoefficients& c, double dt, int n_steps, BallState* state,
                     BallState* trajectory) {
  if (trajectory) trajectory[0] = *state;
  for (int i = 0; i < n_steps; ++i) {
    FlightStepRk4(c, dt, state);
    if (trajectory) trajectory[i + 1] = *state;
  }
}

}  // namespace ttbot::models
