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

/// Velocity [m/s] of the point `point` of a rigid body whose reference point `center` moves
/// with `velocity` and which turns with `angular_velocity` [rad/s]: v + ω × (point − center).
inline Eigen::Vector3d RigidPointVelocity(const Eigen::Vector3d& velocity,
                                          const Eigen::Vector3d& angular_velocity,
                                          const Eigen::Vector3d& center,
                                          const Eigen::Vector3d& point) {
  return velocity + angular_velocity.cross(point - center);
}

}  // namespace ttbot::models
