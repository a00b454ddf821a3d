#pragma once
// The ball's physical coefficients (truth model of the simulated world) and their per-serve
// variation. Numbers from shared/PHYSICS.md unless marked "assumed".
//
// Frames: world frame (x towards the opponent, y to the robot's left, z up), SI units,
// spin ω in rad/s in the world frame.

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <algorithm>

#include "common/random.h"
#include "common/serialize.h"

namespace ttbot::world {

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

/// Nominal coefficients plus the relative spread with which each serve's ball differs
/// (balls, humidity and table spots vary). A spread s draws the coefficient as
/// nominal · (1 + s · U(−1, 1)), uniform so that the draw is bounded; restitutions are then
/// clipped to [0, 1].
struct BallModelConfig {
  BallCoefficients nominal;
  double k_drag_spread = 0.05;
  double k_magnus_spread = 0.10;
  double restitution_spread = 0.02;
  double friction_spread = 0.10;

  template <class A> void Serialize(A* a) {
    using common::Limits;
    a->Visit("nominal", &nominal, "nominal ball coefficients");
    a->Visit("k_drag_spread", &k_drag_spread, "relative half-width of k_drag per serve [1]", Limits::Range(0.0, 0.9));
    a->Visit("k_magnus_spread", &k_magnus_spread, "relative half-width of k_magnus per serve [1]", Limits::Range(0.0, 0.9));
    a->Visit("restitution_spread", &restitution_spread, "relative half-width of every restitution per serve [1]", Limits::Range(0.0, 0.9));
    a->Visit("friction_spread", &friction_spread, "relative half-width of every friction coefficient per serve [1]", Limits::Range(0.0, 0.9));
  }

  /// One serve's coefficients. Always makes exactly 10 draws from `rng` (fixed stream layout).
  BallCoefficients Draw(common::Rng* rng) const {
    BallCoefficients c = nominal;
    auto scale = [rng](double s) { return 1.0 + s * rng->Uniform(-1.0, 1.0); };
    auto restitution = [&](double e) { return std::clamp(e * scale(restitution_spread), 0.0, 1.0); };
    c.k_drag *= scale(k_drag_spread);
    c.k_magnus *= scale(k_magnus_spread);
    c.table_restitution = restitution(c.table_restitution);
    c.table_friction *= scale(friction_spread);
    c.racket_restitution = restitution(c.racket_restitution);
    c.racket_friction *= scale(friction_spread);
    c.net_restitution = restitution(c.net_restitution);
    c.net_friction *= scale(friction_spread);
    c.floor_restitution = restitution(c.floor_restitution);
    c.floor_friction *= scale(friction_spread);
    return c;
  }
};

}  // namespace ttbot::world
