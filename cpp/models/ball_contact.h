#pragma once
// Impulsive contact of a spinning hollow sphere (thin shell, I = 2/3 m r²) with a rigid surface
// of infinite mass: the same model for the table (static), the net, the floor and a moving
// racket. It is the spin-aware bounce of Nakashima et al. 2010 (SICE JCMSI 3(1), "Modeling of
// rebound phenomenon of a rigid ball with friction and elastic effects"), written in impulses
// relative to the moving surface so that with μ = 0 it reduces to the racket mirror law
// v' = v + (1 + e) [n · (v_s − v)] n (shared/PHYSICS.md).
//
// With n the unit surface normal pointing towards the ball centre, v_s the velocity of the
// surface material at the contact point c = p − r n, the contact-point velocity relative to the
// surface is
//   u = v + ω × (−r n) − v_s,   u_n = n · u (< 0 when approaching),   u_t = u − u_n n.
// Normal impulse (restitution e):  J_n = −(1 + e) m u_n.
// Tangential impulse J_t along −u_t: a tangential impulse changes the slip by
//   Δu_t = J_t (1/m + r²/I) = J_t · 5 / (2 m),
// so the impulse that brings the contact point to rolling is J_roll = −(2/5) m u_t.
// Nakashima's case split: if ‖J_roll‖ ≤ μ J_n the ball leaves rolling (J_t = J_roll), else it
// slides throughout the contact (J_t = −μ J_n u_t/‖u_t‖). Then
//   v' = v + (J_n n + J_t) / m,   ω' = ω + (−r n) × J_t / I.
// Spin about n is unchanged (no torsional friction). In the rolling case the outgoing
// tangential velocity is the familiar v_t' = 3/5 v_t + 2/5 (r ω × n + v_s,t).
// Energy (in the surface's frame) never increases: restitution e ≤ 1 and friction only removes
// slip. Allocation-free.
//
// Sensitivity (BallContactJacobian): ∂(v', ω')/∂(v, ω) with the surface held fixed, in the same
// case (rolling / sliding) as the contact. With P = I − n nᵀ, ∂u_n/∂(v, ω) = (nᵀ, 0) and
//   U = ∂u_t/∂(v, ω) = P (I, r [n]ₓ)                       ([n]ₓ w = n × w),
// the tangential impulse per mass jt = J_t/m has
//   rolling  (jt = −(2/5) u_t):          ∂jt = −(2/5) U,
//   sliding  (jt = μ (1 + e) u_n û_t):   ∂jt = μ (1 + e) [(u_n/‖u_t‖)(I − û_t û_tᵀ) U + û_t (nᵀ, 0)],
// and v' = v − (1 + e) u_n n + jt,  ω' = ω − 3/(2r) n × jt give
//   ∂v'/∂(v, ω) = (P − e n nᵀ, 0) + ∂jt,    ∂ω'/∂(v, ω) = (0, I) − 3/(2r) [n]ₓ ∂jt.
// (Static table, n = e_z: u_t = (v_x − r ω_y, v_y + r ω_x), v_z' = −e v_z, ω_x' = ω_x + 3/(2r) jt_y,
// ω_y' = ω_y − 3/(2r) jt_x, ω_z' = ω_z; at zero spin and rolling ∂v'/∂v = diag(3/5, 3/5, −e).)
// It is the derivative away from the switch between the cases (‖J_roll‖ = μ J_n), where the
// contact is not differentiable. The filter's bounce (perception/ball_filter) uses it for its
// saltation matrix.

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "models/ball_model.h"

namespace ttbot::models {

/// A surface at the contact point, in the world frame.
struct ContactSurface {
  Eigen::Vector3d normal = Eigen::Vector3d::UnitZ();          ///< unit, towards the ball
  Eigen::Vector3d point_velocity = Eigen::Vector3d::Zero();  ///< of the surface at the contact [m/s]
  double restitution = 0.93;                                  ///< e [1]
  double friction = 0.25;                                     ///< μ [1]
};

struct ContactResult {
  bool applied = false;        ///< false when the ball was not approaching (u_n ≥ 0): no impulse
  bool sliding = false;        ///< Nakashima's sliding case (else rolling)
  double normal_speed_in = 0;  ///< −u_n before the impulse [m/s]
  double normal_impulse = 0;   ///< J_n [N s]
  double tangential_impulse = 0;  ///< ‖J_t‖ [N s]
};

/// Applies the contact impulse above to `state` (velocity and spin; the position is kept).
/// `mass` [kg] and `radius` [m] of the ball.
ContactResult ApplyBallContact(const ContactSurface& surface, double mass, double radius,
                               BallState* state);

/// ∂(v', ω')/∂(v, ω) of ApplyBallContact(surface, ·, radius, state) (formulas above): rows
/// (v', ω'), columns (v, ω). `before` is the state before the call and `result` what the call
/// returned (its case); the identity when it applied no impulse. Mass does not enter.
Eigen::Matrix<double, 6, 6> BallContactJacobian(const ContactSurface& surface, double radius,
                                                const BallState& before, const ContactResult& result);

/// Velocity [m/s] of the point `point` of a rigid body whose reference point `center` moves
/// with `velocity` and which turns with `angular_velocity` [rad/s]: v + ω × (point − center).
inline Eigen::Vector3d RigidPointVelocity(const Eigen::Vector3d& velocity,
                                          const Eigen::Vector3d& angular_velocity,
                                          const Eigen::Vector3d& center,
                                          const Eigen::Vector3d& point) {
  return velocity + angular_velocity.cross(point - center);
}

}  // namespace ttbot::models
