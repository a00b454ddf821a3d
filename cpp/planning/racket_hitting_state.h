#pragma once
// Racket hitting state: for a striking point h = (p, v_in, t) and a landing target on the
// opponent's court, the racket normal n and racket velocity v_r at impact such that the returned
// ball, under the nominal flight model, clears the net and lands on the target.
//
// Two inverse problems, both on the *nominal* models the world uses for its truth (so the only
// model error left in play is the per-serve spread of the coefficients and the state estimate):
//
// (a) Flight (boundary-value problem). Unknown v_out (3). For a flight time T, Newton on
//       r(v_out) = x(T; p, v_out, ω_out) − (x_t, y_t, z_table + r_ball) = 0,
//     x(T) from RK4 of models/ball_flight.h (drag, Magnus with the outgoing spin held constant,
//     or without Magnus when use_magnus = false). The 3×3 Jacobian ∂x(T)/∂v_out comes from the
//     variational equations integrated with the same RK4 stages (models::FlightStepRk4Tangent):
//       Φ̇_p = Φ_v,  Φ̇_v = A(v) Φ_v,  A = ∂a/∂v = −k_D (‖v‖ I + v vᵀ/‖v‖) + k_M [ω]×.
//     Start: the drag-free ballistic shot v = (x_target − p)/T + ½ g T e_z.
//     Net: clearance c(T) = z(x = 0) − r_ball − net_top (gap between the ball and the net's top
//     edge where the ball crosses the net plane). The preferred T is kept when c ≥ the margin;
//     otherwise T is raised (a higher, slower arc) to the root of c(T) = margin within
//     (T_pref, max_flight_time], keeping the bracket end that clears (search: see below). c(max_flight_time) below
//     the margin is a clear failure (kNetNotCleared). A path that is below the table's top
//     over the table before T, or still rising at T, is rejected the same way.
// (b) Contact (inverse of models/ball_contact.h). The mirror law
//       v_out = v_in + (1 + e_r) [n · (v_r − v_in)] n
//     gives n ∥ (v_out − v_in) and the normal racket speed s = n·v_in + ‖v_out − v_in‖/(1 + e_r).
//     The world's contact adds a friction impulse J_t (rubber μ, sliding or rolling, and the
//     ball's spin at the contact point), so the change of velocity is (J_n n + J_t)/m. The
//     fixed point
//       w = v_out − v_in − J_t(n_k, s_k)/m,   n_{k+1} = w/‖w‖,
//       s_{k+1} = n_{k+1}·v_in + ‖w‖/(1 + e_r)
//     with J_t taken from models::ApplyBallContact itself makes the *modelled* outgoing velocity
//     equal v_out; it stops when ‖v_model − v_out‖ ≤ contact_tolerance. The racket moves along
//     its normal, v_r = s n (no tangential racket velocity: the smallest racket speed that does
//     it) and does not turn (ω_racket = 0).
// Spin coupling: the outgoing spin ω_out (for Magnus in (a)) is estimated by the same contact
// model from the incoming spin given by the caller (zero when the predictor has no estimate).
// (b) runs inside every Newton iteration of (a): each flight uses the ω_out that (b) gives for
// the v_out flown, so a converged flight (‖r‖ ≤ landing_tolerance) is one of a consistent
// (v_out, ω_out) and no separate spin loop is needed. The Jacobian leaves out ∂ω_out/∂v_out
// (the contact is not smooth at the rolling/sliding switch); that makes Newton's convergence
// linear, with a ratio of about 0.1 for realistic shots. Newton keeps the Jacobian of the last
// sensitivity flight as a chord while each step shrinks the residual at least fivefold, and
// starts from the previous solution shifted by the change of the ballistic shot. The flight
// time is raised for the net first to the neighbourhood of the margin (a few trial times, then
// max_flight_time) and then refined by bracketed false position (Illinois) with bisection as
// the fallback. Reported landing point and clearance are then recomputed by flying the
// modelled outgoing state under the full nominal model (Magnus included even when use_magnus
// is false, so that landing_error then shows what ignoring it costs).
//
// World frame, SI units. Allocation-free; the cost is about five RK4 flights of T/dt steps when
// the preferred T clears, a few dozen when it has to be raised.

#include <Eigen/Core>
#include <array>

#include "common/random.h"
#include "common/serialize.h"
#include "models/ball_model.h"
#include "models/racket_geometry.h"
#include "models/table.h"
#include "prediction/ball_trajectory.h"

namespace ttbot::planning {

struct HittingStateConfig {
  /// Landing point: (x, y) of the ball's centre when it touches the opponent's court [m].
  std::array<double, 2> target = {0.8, 0.0};
  /// Half-widths (x, y) of a uniform spread of the target (DrawLandingTarget) [m].
  std::array<double, 2> target_spread = {0.0, 0.0};
  /// Smallest gap between the ball and the net's top edge [m].
  double net_clearance = 0.05;
  /// Preferred flight time from impact to landing [s]; raised when the net is not cleared.
  double flight_time = 0.45;
  double max_flight_time = 1.2;  ///< [s]
  bool use_magnus = true;        ///< Magnus with the estimated outgoing spin in (a)
  /// Nominal coefficients: gravity, radius, mass, k_drag, k_magnus, racket restitution/friction.
  models::BallCoefficients nominal;
  double integration_dt = 0.004;       ///< RK4 step of the flight model [s]
  int max_newton_iterations = 12;      ///< per flight time in (a)
  double landing_tolerance = 1e-4;     ///< ‖r(v_out)‖ accepted in (a) [m]
  int max_bisection_iterations = 30;   ///< bracket refinements of the flight time for the net
  double clearance_tolerance = 1e-4;   ///< bisection stops within this above the margin [m]
  int max_contact_iterations = 40;     ///< fixed point (b)
  double contact_tolerance = 1e-6;     ///< ‖v_model − v_out‖ accepted in (b) [m/s]

  /// Throws std::invalid_argument (flight_time > max_flight_time, dt ≥ flight_time).
  void Check() const;

  template <class A> void Serialize(A* a) {
    using common::Limits;
    a->Visit("target", &target, "landing point (x, y) of the ball centre on the opponent's court [m]", Limits::Range(-5, 5));
    a->Visit("target_spread", &target_spread, "half-widths (x, y) of a uniform spread of the target [m]", Limits::Range(0, 1));
    a->Visit("net_clearance", &net_clearance, "smallest gap between ball and net top [m]", Limits::Range(0, 1));
    a->Visit("flight_time", &flight_time, "preferred flight time from impact to landing [s]", Limits::Range(0.05, 3));
    a->Visit("max_flight_time", &max_flight_time, "longest flight time tried to clear the net [s]", Limits::Range(0.05, 3));
    a->Visit("use_magnus", &use_magnus, "include Magnus with the estimated outgoing spin");
    a->Visit("nominal", &nominal, "nominal ball coefficients of the planner's models");
    a->Visit("integration_dt", &integration_dt, "RK4 step of the flight model [s]", Limits::Range(1e-4, 0.05));
    a->Visit("max_newton_iterations", &max_newton_iterations, "Newton iterations per flight time", Limits::Range(1, 100));
    a->Visit("landing_tolerance", &landing_tolerance, "accepted landing residual of the flight solve [m]", Limits::Range(1e-9, 0.1));
    a->Visit("max_bisection_iterations", &max_bisection_iterations, "bisection steps on the flight time", Limits::Range(1, 100));
    a->Visit("clearance_tolerance", &clearance_tolerance, "bisection stops this close above the margin [m]", Limits::Range(1e-7, 0.1));
    a->Visit("max_contact_iterations", &max_contact_iterations, "fixed-point iterations of the contact inversion", Limits::Range(1, 1000));
    a->Visit("contact_tolerance", &contact_tolerance, "accepted outgoing-velocity residual of the contact inversion [m/s]", Limits::Range(1e-12, 1));
  }
};

enum class HittingStatus {
  kOk = 0,
  kBadInput,           ///< target not on the opponent's court, striking point not before the net
  kFlightNotConverged, ///< Newton in (a) failed for every flight time tried
  kNetNotCleared,      ///< no flight time up to max_flight_time clears the net with the margin
  kContactNotConverged,///< (b) did not meet contact_tolerance, or the racket would not push
                       ///< (the ball would not approach it: u_n ≥ 0)
};

const char* HittingStatusName(HittingStatus s);

struct HittingState {
  HittingStatus status = HittingStatus::kBadInput;
  bool converged = false;  ///< status == kOk
  Eigen::Vector3d normal = Eigen::Vector3d::UnitX();            ///< n, unit, towards the ball
  Eigen::Vector3d racket_velocity = Eigen::Vector3d::Zero();    ///< v_r = s n [m/s]
  /// Blade centre at impact for a central hit: p − (r_ball + half_thickness) n [m].
  Eigen::Vector3d racket_center = Eigen::Vector3d::Zero();
  Eigen::Vector3d ball_velocity_out = Eigen::Vector3d::Zero();  ///< v_out sought in (a) [m/s]
  Eigen::Vector3d ball_spin_out = Eigen::Vector3d::Zero();      ///< ω_out of the contact model [rad/s]
  /// Landing (x, y) [m], time of flight [s] and net clearance [m] of the *modelled* outgoing ball.
  Eigen::Vector2d landing = Eigen::Vector2d::Zero();
  double flight_time = 0;
  double net_clearance = 0;
  double residual = 0;       ///< ‖v_model − v_out‖ of (b) [m/s]
  double landing_error = 0;  ///< ‖landing − target‖ [m]
  int iterations = 0;        ///< flights integrated (cost measure)
};

class RacketHittingState {
 public:
  /// Throws std::invalid_argument from HittingStateConfig::Check.
  RacketHittingState(const HittingStateConfig& config, const models::TableConfig& table,
                     const models::RacketGeometry& racket);

  /// Hitting state for the ball at h (position p, incoming velocity v_in; h.t is carried by the
  /// caller) with incoming spin `spin_in` [rad/s] and landing target (x, y) [m]. Returns
  /// out->status; every field of *out is filled as far as the solve got.
  HittingStatus Compute(const prediction::StrikingPoint& h, const Eigen::Vector3d& spin_in,
                        const Eigen::Vector2d& target, HittingState* out) const;
  /// Same, with the configured target.
  HittingStatus Compute(const prediction::StrikingPoint& h, const Eigen::Vector3d& spin_in,
                        HittingState* out) const;

  const HittingStateConfig& config() const { return config_; }

  /// Contact inversion (b) alone: the racket normal n and normal speed s (racket velocity s n,
  /// not turning) that send a ball arriving with v_in, ω_in away with v_out under the world's
  /// contact model with the nominal coefficients; ω_out is the spin it leaves with. False when
  /// no racket does it within contact_tolerance (*residual says how close it came).
  bool InvertContact(const Eigen::Vector3d& v_in, const Eigen::Vector3d& w_in, const Eigen::Vector3d& v_out,
                     Eigen::Vector3d* n, double* s, Eigen::Vector3d* w_out, double* residual) const;

 private:
  struct Flight;
  struct WarmStart;  // the last solution and Jacobian, carried from solve to solve
  struct Shot;       // p, v_in, ω_in and the landing goal (x_t, y_t, z_table + r_ball)
  bool FlyWithSensitivity(const Eigen::Vector3d& p, const Eigen::Vector3d& v, const Eigen::Vector3d& w,
                          double t_flight, bool sensitivity, Flight* f) const;
  bool SolveFixedTime(const Shot& shot, double t_flight, Eigen::Vector3d* v, WarmStart* warm, Flight* f,
                      int* flights) const;
  HittingStatus SolveFlight(const Shot& shot, Eigen::Vector3d* v, double* t_flight, WarmStart* warm,
                            int* flights) const;

  HittingStateConfig config_;
  models::TableConfig table_;
  models::RacketGeometry racket_;
};

/// The configured target plus a uniform draw within target_spread (2 draws from `rng`).
Eigen::Vector2d DrawLandingTarget(const HittingStateConfig& config, common::Rng* rng);

}  // namespace ttbot::planning
