#pragma once
// Free flight of a spinning ball (world frame, SI units):
//
//   ṗ = v
//   v̇ = a(v, ω) = −g e_z − k_D ‖v‖ v + k_M (ω × v)      (drag and Magnus, shared/PHYSICS.md)
//   ω̇ = 0
//
// Spin is held constant in flight: shared/PHYSICS.md gives no spin-down coefficient, and the
// truth model does not invent one (the per-serve spread of k_M in ball_model.h already covers
// a weaker Magnus effect late in flight). Integration is classical fixed-step RK4; nothing
// allocates.

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "models/ball_model.h"

namespace ttbot::models {

/// a(v, ω) = −g e_z − k_D ‖v‖ v + k_M (ω × v) [m/s²].
inline Eigen::Vector3d BallAcceleration(const Eigen::Vector3d& vel, const Eigen::Vector3d& spin,
                                        const BallCoefficients& c) {
  Eigen::Vector3d a = -c.k_drag * vel.norm() * vel + c.k_magnus * spin.cross(vel);
  a.z() -= c.gravity;
  return a;
}

/// Advances `state` by one classical RK4 step of length dt [s] (dt may be 0). The position
/// update uses the four stage velocities, so the (p, v) pair is integrated as one system.
void FlightStepRk4(const BallCoefficients& c, double dt, BallState* state);

/// Advances `state` by n_steps RK4 steps of dt; writes n_steps + 1 states into `trajectory`
/// (the initial one first) when it is not null.
void IntegrateFlight(const BallCoefficients& c, double dt, int n_steps, BallState* state,
                     BallState* trajectory = nullptr);

}  // namespace ttbot::models
