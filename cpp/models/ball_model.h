#pragma once
// The ball's state and physical coefficients: one model for the simulated world's truth (which
// draws them per serve, sim/world/ball_model_config.h), the filter, the predictor and the hitting
// state (which use nominal values). Numbers from shared/PHYSICS.md unless marked "assumed".
//
// Frames: world frame (x towards the opponent, y to the robot's left, z up), SI units,
// spin ω in rad/s in the world frame.

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "common/serialize.h"

namespace ttbot::models {

/// State of the ball's centre: position [m], velocity [m/s], angular velocity ω [rad/s],
/// all in the world frame.
struct BallState {
  Eigen::Vector3d pos = Eigen::Vector3d::Zero();
  Eigen::Vector3d vel = Eigen::Vector3d::Zero();
  Eigen::Vector3d spin = Eigen::Vector3d::Zero();
};

/// Coefficients of flight (ball_flight.h) and contact (ball_contact.h).
struct BallCoefficients {
  double gravity = 9.81;     ///< [m/s²], along −z
  double radius = 0.020;     ///< ITTF 40 mm ball [m]
  double mass = 0.0027;      ///< ITTF 2.7 g [kg]
  /// Quadratic drag a = −k_D ‖v‖ v, k_D = ρ C_D A / (2 m); fitted values around 0.14 1/m.
  double k_drag = 0.14;
  /// Magnus a = k_M (ω × v) with ω in rad/s; literature spans 0.001–0.008.
  double k_magnus = 0.004;
  // Table: spin-aware bounce of Nakashima et al. 2010 with e ≈ 0.93, μ ≈ 0.25.
  double table_restitution = 0.93;
  double table_friction = 0.25;
  // Racket: mirror law with e_r ≈ 0.78; the tangential part uses the same Coulomb model as the
  // table, with a rubber friction coefficient (assumed: inverted rubber grips far more).
  double racket_restitution = 0.78;
  double racket_friction = 0.5;
  // Net (assumed): a soft mesh that absorbs most of the normal speed.
  double net_restitution = 0.1;
  double net_friction = 0.4;
  // Floor (assumed): a hard floor.
  double floor_restitution = 0.8;
  double floor_friction = 0.3;

  template <class A> void Serialize(A* a) {
    using common::Limits;
    a->Visit("gravity", &gravity, "gravitational acceleration [m/s^2]", Limits::Range(0.0, 20.0));
    a->Visit("radius", &radius, "ball radius [m]", Limits::Range(0.005, 0.1));
    a->Visit("mass", &mass, "ball mass [kg]", Limits::Range(0.0005, 0.05));
    a->Visit("k_drag", &k_drag, "drag coefficient k_D in a = -k_D |v| v [1/m]", Limits::Range(0.0, 1.0));
    a->Visit("k_magnus", &k_magnus, "Magnus coefficient k_M in a = k_M (w x v), w in rad/s [1]", Limits::Range(0.0, 0.05));
    a->Visit("table_restitution", &table_restitution, "normal restitution on the table [1]", Limits::Range(0.0, 1.0));
    a->Visit("table_friction", &table_friction, "Coulomb friction on the table [1]", Limits::Range(0.0, 2.0));
    a->Visit("racket_restitution", &racket_restitution, "normal restitution on the racket [1]", Limits::Range(0.0, 1.0));
    a->Visit("racket_friction", &racket_friction, "Coulomb friction on the racket rubber [1]", Limits::Range(0.0, 2.0));
    a->Visit("net_restitution", &net_restitution, "normal restitution on the net [1]", Limits::Range(0.0, 1.0));
    a->Visit("net_friction", &net_friction, "Coulomb friction on the net [1]", Limits::Range(0.0, 2.0));
    a->Visit("floor_restitution", &floor_restitution, "normal restitution on the floor [1]", Limits::Range(0.0, 1.0));
    a->Visit("floor_friction", &floor_friction, "Coulomb friction on the floor [1]", Limits::Range(0.0, 2.0));
  }
};

/// The coefficients as a flat array (opponent_stroke_t.ball_coefficients, the data sets' stroke
/// rows): gravity, radius, mass, k_drag, k_magnus, then restitution and friction of the table,
/// the racket, the net and the floor.
inline constexpr int kBallCoefficientCount = 13;
inline constexpr double BallCoefficients::*kBallCoefficientFields[kBallCoefficientCount] = {
    &BallCoefficients::gravity,           &BallCoefficients::radius,         &BallCoefficients::mass,
    &BallCoefficients::k_drag,            &BallCoefficients::k_magnus,       &BallCoefficients::table_restitution,
    &BallCoefficients::table_friction,    &BallCoefficients::racket_restitution,
    &BallCoefficients::racket_friction,   &BallCoefficients::net_restitution, &BallCoefficients::net_friction,
    &BallCoefficients::floor_restitution, &BallCoefficients::floor_friction};
inline void BallCoefficientsToArray(const BallCoefficients& c, double* out) {
  for (int i = 0; i < kBallCoefficientCount; ++i) out[i] = c.*kBallCoefficientFields[i];
}
inline BallCoefficients BallCoefficientsFromArray(const double* v) {
  BallCoefficients c;
  for (int i = 0; i < kBallCoefficientCount; ++i) c.*kBallCoefficientFields[i] = v[i];
  return c;
}

}  // namespace ttbot::models
