#pragma once
// Free flight of a spinning ball (world frame, SI units), and its sensitivities:
//
//   ṗ = v
//   v̇ = a(v, ω) = −g e_z − k_D ‖v‖ v + k_M (ω × v)      (drag and Magnus, shared/PHYSICS.md)
//   ω̇ = 0
//
// Spin is held constant in flight: shared/PHYSICS.md gives no spin-down coefficient, and the
// truth model does not invent one (the per-serve spread of k_M in ball_model.h already covers
// a weaker Magnus effect late in flight). Integration is classical fixed-step RK4; nothing
// allocates.
//
// Partial derivatives of the acceleration ([u]ₓ the cross-product matrix, u × w = [u]ₓ w):
//
//   ∂a/∂v = −k_D (‖v‖ I + v vᵀ/‖v‖) + k_M [ω]ₓ      (the drag part is 0 at v = 0, its limit)
//   ∂a/∂ω = −k_M [v]ₓ                               (ω × v = −v × ω)
//
// and two derivatives of the discrete flight map (the RK4 step), each the exact derivative of
// FlightStepRk4's arithmetic, stage by stage (so a state and its derivative always belong to
// the same discretisation):
//   FlightStepRk4Jacobian  ∂x⁺/∂x of one step, x = (p, v, ω): forms ∂a/∂v and ∂a/∂ω once per
//                          stage (the filter's state transition F, ω columns included);
//   FlightStepRk4Tangent   carries a tangent (Φ_p, Φ_v) = ∂(p, v)/∂θ through one step, by the
//                          variational equations Φ̇_p = Φ_v, Φ̇_v = (∂a/∂v) Φ_v with the same
//                          stages, never forming ∂a/∂v (BallAccelerationJacobianTimes; the
//                          hitting state's ∂x(T)/∂v_out over a whole flight).
// Both compute the same derivative; each keeps the arithmetic (and so the last bits) its caller
// had before the model was shared, and each is the cheaper for its use.
//
// The world's truth (sim/world/ball_simulator), the filter (perception/ball_filter), the
// predictor (prediction/flight_predictor) and the hitting state (planning/racket_hitting_state)
// all fly the ball by these functions.

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "models/ball_model.h"

namespace ttbot::models {

/// a(v, ω) = −g e_z − k_D ‖v‖ v + k_M (ω × v) [m/s²]; `speed` (if not null) gets ‖v‖ for the
/// sensitivities below. The sum is formed as (drag + Magnus) − g e_z.
inline Eigen::Vector3d BallAcceleration(const Eigen::Vector3d& vel, const Eigen::Vector3d& spin,
                                        const BallCoefficients& c, double* speed = nullptr) {
  const double s = vel.norm();
  if (speed) *speed = s;
  Eigen::Vector3d a = -c.k_drag * s * vel + c.k_magnus * spin.cross(vel);
  a.z() -= c.gravity;
  return a;
}

/// The spin-free model's acceleration a(v) = −g e_z − k_D ‖v‖ v (no Magnus term, whatever
/// c.k_magnus), formed as drag − g e_z; `speed` (if not null) gets ‖v‖.
inline Eigen::Vector3d BallAccelerationNoMagnus(const Eigen::Vector3d& vel, const BallCoefficients& c,
                                                double* speed = nullptr) {
  const double s = vel.norm();
  if (speed) *speed = s;
  Eigen::Vector3d a = -c.k_drag * s * vel;
  a.z() -= c.gravity;
  return a;
}

/// [u]ₓ: the matrix with [u]ₓ w = u × w.
inline Eigen::Matrix3d CrossMatrix(const Eigen::Vector3d& u) {
  Eigen::Matrix3d m;
  m << 0, -u.z(), u.y(), u.z(), 0, -u.x(), -u.y(), u.x(), 0;
  return m;
}

/// ∂a/∂v = −k_D (‖v‖ I + v vᵀ/‖v‖) + k_M [ω]ₓ at (vel, spin); `speed` = ‖vel‖ (as handed out by
/// BallAcceleration). With k_M = 0 the Magnus term is skipped (the same numbers, fewer operations);
/// so it is also the Jacobian of BallAccelerationNoMagnus when called with k_M = 0.
inline Eigen::Matrix3d BallAccelerationJacobianVel(const Eigen::Vector3d& vel, double speed,
                                                   const Eigen::Vector3d& spin, const BallCoefficients& c) {
  Eigen::Matrix3d A = -c.k_drag * speed * Eigen::Matrix3d::Identity();
  if (speed > 0) A -= (c.k_drag / speed) * vel * vel.transpose();
  if (c.k_magnus != 0.0) A += c.k_magnus * CrossMatrix(spin);
  return A;
}

/// ∂a/∂ω = −k_M [v]ₓ at vel.
inline Eigen::Matrix3d BallAccelerationJacobianSpin(const Eigen::Vector3d& vel, const BallCoefficients& c) {
  return -c.k_magnus * CrossMatrix(vel);
}

/// (∂a/∂v) Φ for a 3×3 Φ without forming ∂a/∂v:
///   −k_D ‖v‖ Φ − (k_D/‖v‖) v (vᵀ Φ) + k_M ω × Φ (column by column);   `speed` = ‖vel‖.
inline Eigen::Matrix3d BallAccelerationJacobianTimes(const Eigen::Vector3d& vel, double speed,
                                                     const Eigen::Vector3d& spin, const BallCoefficients& c,
                                                     const Eigen::Matrix3d& phi) {
  Eigen::Matrix3d q = -c.k_drag * speed * phi;
  if (speed > 0.0) q.noalias() -= (c.k_drag / speed) * vel * (vel.transpose() * phi);
  const Eigen::Vector3d m = c.k_magnus * spin;
  for (int j = 0; j < 3; ++j) q.col(j) += m.cross(phi.col(j));
  return q;
}

/// Advances `state` by one classical RK4 step of length dt [s] (dt may be 0). The position
/// update uses the four stage velocities, so the (p, v) pair is integrated as one system.
void FlightStepRk4(const BallCoefficients& c, double dt, BallState* state);

/// Advances `state` by n_steps RK4 steps of dt; writes n_steps + 1 states into `trajectory`
/// (the initial one first) when it is not null.
void IntegrateFlight(const BallCoefficients& c, double dt, int n_steps, BallState* state,
                     BallState* trajectory = nullptr);

/// The non-trivial blocks of ∂x⁺/∂x of one RK4 step, x = (p, v, ω): ∂p⁺/∂p = I, ∂v⁺/∂p = 0,
/// ∂ω⁺/∂(p, v) = 0 and ∂ω⁺/∂ω = I (ω is constant in flight, and p does not enter a).
struct FlightStepJacobian {
  Eigen::Matrix3d pos_vel;   ///< ∂p⁺/∂v
  Eigen::Matrix3d vel_vel;   ///< ∂v⁺/∂v
  Eigen::Matrix3d pos_spin;  ///< ∂p⁺/∂ω (not computed for the spin-free model)
  Eigen::Matrix3d vel_spin;  ///< ∂v⁺/∂ω (not computed for the spin-free model)
};

/// FlightStepRk4 (the same state, bit for bit) and its derivative ∂x⁺/∂x, stage by stage:
/// with A_i = ∂a/∂v and B_i = ∂a/∂ω at stage i, D_1 = I, E_1 = 0 and
///   D_{i+1} = I + c_i h A_i D_i,   E_{i+1} = c_i h (A_i E_i + B_i)   (c = ½, ½, 1),
///   ∂p⁺/∂v = h/6 (D_1 + 2 D_2 + 2 D_3 + D_4),   ∂v⁺/∂v = I + h/6 Σ w_i A_i D_i,
///   ∂p⁺/∂ω = h/6 (2 E_2 + 2 E_3 + E_4),          ∂v⁺/∂ω = h/6 Σ w_i (A_i E_i + B_i),
/// w = (1, 2, 2, 1). `magnus` false: the spin-free model instead, a = BallAccelerationNoMagnus
/// (B_i = 0; pos_spin and vel_spin are left untouched), the cheaper step of a filter that does
/// not estimate the spin.
void FlightStepRk4Jacobian(const BallCoefficients& c, double dt, BallState* state, FlightStepJacobian* jac,
                           bool magnus = true);

/// FlightStepRk4 (the same state, bit for bit) carrying the tangent (Φ_p, Φ_v) = ∂(p, v)/∂θ of
/// a parameter θ on which ω does not depend (e.g. the velocity at the start of the flight, with
/// Φ_p = 0, Φ_v = I there):
///   P_1 = Φ_v,  Q_i = A_i P_i (BallAccelerationJacobianTimes),  P_{i+1} = Φ_v + c_i h Q_i,
///   Φ_p += h/6 (P_1 + 2 P_2 + 2 P_3 + P_4),   Φ_v += h/6 (Q_1 + 2 Q_2 + 2 Q_3 + Q_4).
void FlightStepRk4Tangent(const BallCoefficients& c, double dt, BallState* state, Eigen::Matrix3d* phi_pos,
                          Eigen::Matrix3d* phi_vel);

}  // namespace ttbot::models
