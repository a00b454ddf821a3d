#include "planning/racket_hitting_state.h"

#include <Eigen/LU>
#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

#include "models/ball_contact.h"
#include "models/ball_flight.h"

namespace ttbot::planning {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();
constexpr double kMaxNewtonStep = 10.0;   // [m/s] a Newton step longer than this is shortened
constexpr double kChordContraction = 0.2;  // a chord step must shrink the residual this much
constexpr double kChordTimeChange = 0.01;  // relative change of T beyond which J is refreshed
// Raising T for the net: at most kRaiseSteps trial times before max_flight_time, each at most
// kRaiseFraction of (max_flight_time − flight_time) and at least kMinRaise above the last.
constexpr int kRaiseSteps = 3;
constexpr double kRaiseFraction = 0.15;
constexpr double kMinRaise = 1e-4;  // [s]
constexpr int kHermiteIterations = 6;     // Newton on the cubic for a crossing inside one step
constexpr double kLandingSearchSlack = 0.5;  // [s] flown beyond max_flight_time to find the landing

// Cubic Hermite through the two RK4 end states (p0, v0), (p1, v1) of a step of length h, at
// s ∈ [0, 1], and its derivative d/ds.
Eigen::Vector3d HermiteAt(const Eigen::Vector3d& p0, const Eigen::Vector3d& v0, const Eigen::Vector3d& p1,
                          const Eigen::Vector3d& v1, double h, double s) {
  const double s2 = s * s, s3 = s2 * s;
  return (2 * s3 - 3 * s2 + 1) * p0 + (s3 - 2 * s2 + s) * h * v0 + (-2 * s3 + 3 * s2) * p1 + (s3 - s2) * h * v1;
}
Eigen::Vector3d HermiteDs(const Eigen::Vector3d& p0, const Eigen::Vector3d& v0, const Eigen::Vector3d& p1,
                          const Eigen::Vector3d& v1, double h, double s) {
  const double s2 = s * s;
  return (6 * s2 - 6 * s) * p0 + (3 * s2 - 4 * s + 1) * h * v0 + (-6 * s2 + 6 * s) * p1 + (3 * s2 - 2 * s) * h * v1;
}

// s ∈ [0, 1] where component `axis` of the Hermite path crosses `value` (the end points bracket
// it): Newton from the linear interpolation, kept inside [0, 1].
double HermiteCrossing(const Eigen::Vector3d& p0, const Eigen::Vector3d& v0, const Eigen::Vector3d& p1,
                       const Eigen::Vector3d& v1, double h, int axis, double value) {
  const double d = p1[axis] - p0[axis];
  double s = d != 0.0 ? std::clamp((value - p0[axis]) / d, 0.0, 1.0) : 0.5;
  for (int i = 0; i < kHermiteIterations; ++i) {
    const double g = HermiteAt(p0, v0, p1, v1, h, s)[axis] - value;
    const double dg = HermiteDs(p0, v0, p1, v1, h, s)[axis];
    if (dg == 0.0) break;
    s = std::clamp(s - g / dg, 0.0, 1.0);
  }
  return s;
}

// Drag-free ballistic shot from p to `goal` in time T.
Eigen::Vector3d Ballistic(const Eigen::Vector3d& p, const Eigen::Vector3d& goal, double T, double g) {
  Eigen::Vector3d v = (goal - p) / T;
  v.z() += 0.5 * g * T;
  return v;
}

}  // namespace

struct RacketHittingState::Flight {
  Eigen::Vector3d pos = Eigen::Vector3d::Zero();  // x(T)
  Eigen::Vector3d vel = Eigen::Vector3d::Zero();  // v(T)
  Eigen::Matrix3d dpos_dv = Eigen::Matrix3d::Zero();  // ∂x(T)/∂v_out
  double net_clearance = -kInf;  // z(x = 0) − r − net_top; −∞ when x = 0 is not crossed
  bool below_table = false;      // over the table below its top before T
};

// What one solve leaves for the next (within one Compute): the last converged (v, T), shifted
// by the change of the ballistic shot to start Newton at another T, and the inverse Jacobian of
// the last sensitivity flight, reused as a chord while it still contracts.
struct RacketHittingState::WarmStart {
  bool have_solution = false;
  Eigen::Vector3d v = Eigen::Vector3d::Zero();
  double t = 0.0;
  bool have_jacobian = false;
  Eigen::Matrix3d jacobian_inverse = Eigen::Matrix3d::Zero();
  double jacobian_t = 0.0;
  bool contact_failed = false;  // the last Newton stopped because (b) found no racket
};

struct RacketHittingState::Shot {
  Eigen::Vector3d p, v_in, w_in, goal;
};

void HittingStateConfig::Check() const {
  if (!(flight_time <= max_flight_time))
    throw std::invalid_argument("flight_time must not exceed max_flight_time");
  if (!(integration_dt > 0.0) || !(integration_dt < flight_time))
    throw std::invalid_argument("integration_dt must be positive and below flight_time");
}

const char* HittingStatusName(HittingStatus s) {
  switch (s) {
    case HittingStatus::kOk: return "ok";
    case HittingStatus::kBadInput: return "bad_input";
    case HittingStatus::kFlightNotConverged: return "flight_not_converged";
    case HittingStatus::kNetNotCleared: return "net_not_cleared";
    case HittingStatus::kContactNotConverged: return "contact_not_converged";
  }
  return "?";
}

Eigen::Vector2d DrawLandingTarget(const HittingStateConfig& config, common::Rng* rng) {
  const double dx = rng->Uniform(-config.target_spread[0], config.target_spread[0]);
  const double dy = rng->Uniform(-config.target_spread[1], config.target_spread[1]);
  return Eigen::Vector2d(config.target[0] + dx, config.target[1] + dy);
}

RacketHittingState::RacketHittingState(const HittingStateConfig& config, const models::TableConfig& table,
                                       const models::RacketGeometry& racket)
    : config_(config), table_(table), racket_(racket) {
  config_.Check();
}

bool RacketHittingState::FlyWithSensitivity(const Eigen::Vector3d& p, const Eigen::Vector3d& v,
                                            const Eigen::Vector3d& w, double t_flight, bool sensitivity,
                                            Flight* f) const {
  const models::BallCoefficients& c = config_.nominal;
  // T is split into whole steps so that the flight ends exactly at T.
  const int n = std::max(1, static_cast<int>(std::ceil(t_flight / config_.integration_dt - 1e-9)));
  const double h = t_flight / n;
  const double z_top = table_.height + c.radius;
  models::BallState ball;
  ball.pos = p;
  ball.vel = v;
  ball.spin = w;
  const Eigen::Vector3d& pos = ball.pos;
  const Eigen::Vector3d& vel = ball.vel;
  Eigen::Matrix3d phi_p = Eigen::Matrix3d::Zero(), phi_v = Eigen::Matrix3d::Identity();
  f->net_clearance = -kInf;
  f->below_table = false;
  for (int k = 0; k < n; ++k) {
    // The RK4 step of the flight model, with the variational system (Φ_p, Φ_v) carried by the
    // same stages, so Φ_p is the derivative of the discrete flight map.
    const Eigen::Vector3d pos0 = pos, vel0 = vel;
    if (sensitivity)
      models::FlightStepRk4Tangent(c, h, &ball, &phi_p, &phi_v);
    else
      models::FlightStepRk4(c, h, &ball);
    if (pos0.x() < 0.0 && pos.x() >= 0.0) {
      const double s = HermiteCrossing(pos0, vel0, pos, vel, h, 0, 0.0);
      f->net_clearance = HermiteAt(pos0, vel0, pos, vel, h, s).z() - c.radius - table_.net_top();
    }
    if (k + 1 < n && std::abs(pos.x()) <= table_.half_length() && std::abs(pos.y()) <= table_.half_width() &&
        pos.z() < z_top)
      f->below_table = true;
  }
  f->pos = pos;
  f->vel = vel;
  if (sensitivity) f->dpos_dv = phi_p;
  return pos.allFinite() && vel.allFinite();
}

bool RacketHittingState::SolveFixedTime(const Shot& shot, double t_flight, Eigen::Vector3d* v, WarmStart* warm,
                                        Flight* f, int* flights) const {
  // Newton with the variational Jacobian; a Jacobian from a nearby flight time is kept (chord
  // steps, flights without sensitivity) as long as each step shrinks the residual enough. Every
  // flight uses the outgoing spin that the contact inversion gives for the v flown.
  bool refresh = !warm->have_jacobian || std::abs(t_flight - warm->jacobian_t) > kChordTimeChange * t_flight;
  double previous = kInf;
  warm->contact_failed = false;
  Eigen::Vector3d w = Eigen::Vector3d::Zero(), n;
  for (int it = 0; it < config_.max_newton_iterations; ++it) {
    double s, residual;
    if (config_.use_magnus && !InvertContact(shot.v_in, shot.w_in, *v, &n, &s, &w, &residual)) {
      warm->contact_failed = true;
      return false;
    }
    ++*flights;
    if (!FlyWithSensitivity(shot.p, *v, w, t_flight, refresh, f)) return false;
    const Eigen::Vector3d r = f->pos - shot.goal;
    const double norm = r.norm();
    if (norm <= config_.landing_tolerance) return true;
    if (refresh) {
      bool invertible = false;
      f->dpos_dv.computeInverseWithCheck(warm->jacobian_inverse, invertible, 1e-12);
      if (!invertible) return false;
      warm->have_jacobian = true;
      warm->jacobian_t = t_flight;
      refresh = false;
    } else if (norm > kChordContraction * previous) {
      refresh = true;  // fly the same v again, with the sensitivity
      continue;
    }
    previous = norm;
    Eigen::Vector3d step = -warm->jacobian_inverse * r;
    const double len = step.norm();
    if (len > kMaxNewtonStep) step *= kMaxNewtonStep / len;
    *v += step;
  }
  return false;
}

HittingStatus RacketHittingState::SolveFlight(const Shot& shot, Eigen::Vector3d* v, double* t_flight,
                                              WarmStart* warm, int* flights) const {
  const double g = config_.nominal.gravity;
  const Eigen::Vector3d& p = shot.p;
  const Eigen::Vector3d& goal = shot.goal;
  struct Eval {
    bool converged = false;
    bool clears = false;
    double excess = -kInf;  // clearance − margin; −∞ for a rejected path
    Eigen::Vector3d v = Eigen::Vector3d::Zero();
  };
  Flight f;
  auto evaluate = [&](double T) {
    Eval e;
    e.v = Ballistic(p, goal, T, g);
    if (warm->have_solution) e.v += warm->v - Ballistic(p, goal, warm->t, g);
    e.converged = SolveFixedTime(shot, T, &e.v, warm, &f, flights);
    if (!e.converged) return e;
    warm->have_solution = true;
    warm->v = e.v;
    warm->t = T;
    if (f.below_table || f.vel.z() >= 0.0) return e;
    e.excess = f.net_clearance - config_.net_clearance;
    e.clears = e.excess >= 0.0;
    return e;
  };

  const double t_pref = config_.flight_time;
  const Eval pref = evaluate(t_pref);
  if (pref.clears) {
    *v = pref.v;
    *t_flight = t_pref;
    return HittingStatus::kOk;
  }
  // Raise T: secant steps through the two highest failing flight times aimed a little above the
  // margin, else fixed steps; max_flight_time only when these do not clear.
  double lo_t = t_pref, lo2_t = 0.0;
  Eval lo = pref, lo2;
  const double t_max = config_.max_flight_time;
  double hi_t = t_max;
  Eval hi;
  for (int k = 0; k < kRaiseSteps && !hi.clears; ++k) {
    double T = lo_t + kRaiseFraction * (t_max - t_pref);
    if (k > 0 && std::isfinite(lo.excess) && std::isfinite(lo2.excess) && lo.excess > lo2.excess) {
      const double aim = 2.0 * config_.clearance_tolerance;
      T = lo_t + (aim - lo.excess) * (lo_t - lo2_t) / (lo.excess - lo2.excess);
    }
    T = std::clamp(T, lo_t + kMinRaise, lo_t + kRaiseFraction * (t_max - t_pref));
    if (T >= t_max) break;
    const Eval e = evaluate(T);
    if (e.clears) {
      hi_t = T;
      hi = e;
    } else {
      lo2_t = lo_t;
      lo2 = lo;
      lo_t = T;
      lo = e;
    }
  }
  if (!hi.clears) {
    hi = evaluate(t_max);
    if (!hi.clears)
      return (lo.converged || hi.converged) ? HittingStatus::kNetNotCleared : HittingStatus::kFlightNotConverged;
  }
  // Bracket (lo fails, hi clears). Illinois false position on excess(T) where both ends have a
  // value, plain bisection otherwise; hi stays a clearing solution throughout. lo_excess and
  // hi_excess are the secant's (Illinois-halved) values; hi.excess is the true one.
  double lo_excess = lo.excess, hi_excess = hi.excess;
  int side = 0;
  for (int it = 0; it < config_.max_bisection_iterations; ++it) {
    if (hi.excess <= config_.clearance_tolerance) break;
    double mid = 0.5 * (lo_t + hi_t);
    if (std::isfinite(lo_excess)) {
      const double secant = hi_t - hi_excess * (hi_t - lo_t) / (hi_excess - lo_excess);
      // Kept well inside the bracket so that a bad secant costs no more than bisection.
      const double margin = 0.02 * (hi_t - lo_t);
      if (std::isfinite(secant)) mid = std::clamp(secant, lo_t + margin, hi_t - margin);
    }
    const Eval e = evaluate(mid);
    if (e.clears) {
      hi_t = mid;
      hi = e;
      hi_excess = e.excess;
      if (side == +1 && std::isfinite(lo_excess)) lo_excess *= 0.5;  // Illinois
      side = +1;
    } else {
      lo_t = mid;
      lo_excess = e.excess;
      if (side == -1) hi_excess *= 0.5;
      side = -1;
    }
  }
  *v = hi.v;
  *t_flight = hi_t;
  return HittingStatus::kOk;
}

bool RacketHittingState::InvertContact(const Eigen::Vector3d& v_in, const Eigen::Vector3d& w_in,
                                       const Eigen::Vector3d& v_out, Eigen::Vector3d* n, double* s,
                                       Eigen::Vector3d* w_out, double* residual) const {
  const models::BallCoefficients& c = config_.nominal;
  models::ContactSurface surface;
  surface.restitution = c.racket_restitution;
  surface.friction = c.racket_friction;
  const Eigen::Vector3d dv = v_out - v_in;
  Eigen::Vector3d w = dv;  // J_n n / m sought; J_t = 0 to start (the plain mirror law)
  *residual = kInf;
  for (int it = 0; it < config_.max_contact_iterations; ++it) {
    const double w_norm = w.norm();
    if (!(w_norm > 0.0)) return false;
    *n = w / w_norm;
    *s = n->dot(v_in) + w_norm / (1.0 + surface.restitution);
    surface.normal = *n;
    surface.point_velocity = *s * *n;
    models::BallState ball;
    ball.vel = v_in;
    ball.spin = w_in;
    if (!models::ApplyBallContact(surface, c.mass, c.radius, &ball).applied) return false;
    *w_out = ball.spin;
    *residual = (ball.vel - v_out).norm();
    if (*residual <= config_.contact_tolerance) return true;
    const Eigen::Vector3d dv_model = ball.vel - v_in;
    const Eigen::Vector3d jt = dv_model - n->dot(dv_model) * *n;  // J_t / m of the model
    w = dv - jt;
  }
  return false;
}

HittingStatus RacketHittingState::Compute(const prediction::StrikingPoint& h, const Eigen::Vector3d& spin_in,
                                          HittingState* out) const {
  return Compute(h, spin_in, Eigen::Vector2d(config_.target[0], config_.target[1]), out);
}

HittingStatus RacketHittingState::Compute(const prediction::StrikingPoint& h, const Eigen::Vector3d& spin_in,
                                          const Eigen::Vector2d& target, HittingState* out) const {
  *out = HittingState{};
  const models::BallCoefficients& c = config_.nominal;
  auto finish = [out](HittingStatus s) {
    out->status = s;
    out->converged = s == HittingStatus::kOk;
    return s;
  };
  const Eigen::Vector3d& p = h.pos;
  const bool target_on_court = target.allFinite() && target.x() > 0.0 && target.x() <= table_.half_length() &&
                               std::abs(target.y()) <= table_.half_width();
  const bool before_net = p.allFinite() && h.vel.allFinite() && spin_in.allFinite() &&
                          p.x() < -(0.5 * table_.net_thickness + c.radius);
  const bool under_table_top = std::abs(p.x()) <= table_.half_length() && std::abs(p.y()) <= table_.half_width() &&
                               p.z() < table_.height + c.radius;
  if (!target_on_court || !before_net || under_table_top) return finish(HittingStatus::kBadInput);

  const Shot shot{p, h.vel, spin_in, Eigen::Vector3d(target.x(), target.y(), table_.height + c.radius)};
  WarmStart warm;
  Eigen::Vector3d v_out = Eigen::Vector3d::Zero(), n = Eigen::Vector3d::UnitX(), w_out = Eigen::Vector3d::Zero();
  double t_flight = 0.0, s = 0.0, residual = kInf;
  const HittingStatus fs = SolveFlight(shot, &v_out, &t_flight, &warm, &out->iterations);
  out->ball_velocity_out = v_out;
  out->flight_time = t_flight;
  if (fs != HittingStatus::kOk)
    return finish(fs == HittingStatus::kFlightNotConverged && warm.contact_failed ? HittingStatus::kContactNotConverged
                                                                                 : fs);
  // The contact inversion for the solution (the one its last flight used when use_magnus).
  const bool contact_ok = InvertContact(h.vel, spin_in, v_out, &n, &s, &w_out, &residual);
  out->normal = n;
  out->racket_velocity = s * n;
  out->ball_spin_out = w_out;
  out->residual = residual;
  if (!contact_ok) return finish(HittingStatus::kContactNotConverged);
  out->racket_center = p - (c.radius + racket_.half_thickness) * n;

  // The modelled outgoing ball (the contact model's v, ω from the racket found) flown under the
  // full nominal model, Magnus included, until it comes down to the table's top.
  models::ContactSurface surface;
  surface.normal = n;
  surface.point_velocity = s * n;
  surface.restitution = c.racket_restitution;
  surface.friction = c.racket_friction;
  models::BallState ball;
  ball.pos = p;
  ball.vel = h.vel;
  ball.spin = spin_in;
  models::ApplyBallContact(surface, c.mass, c.radius, &ball);
  const double dt = config_.integration_dt;
  const int max_steps = static_cast<int>(std::ceil((config_.max_flight_time + kLandingSearchSlack) / dt));
  out->net_clearance = -kInf;
  ++out->iterations;
  bool landed = false;
  for (int k = 0; k < max_steps && !landed; ++k) {
    const models::BallState prev = ball;
    models::FlightStepRk4(c, dt, &ball);
    if (prev.pos.x() < 0.0 && ball.pos.x() >= 0.0) {
      const double sx = HermiteCrossing(prev.pos, prev.vel, ball.pos, ball.vel, dt, 0, 0.0);
      out->net_clearance = HermiteAt(prev.pos, prev.vel, ball.pos, ball.vel, dt, sx).z() - c.radius - table_.net_top();
    }
    if (prev.pos.z() > shot.goal.z() && ball.pos.z() <= shot.goal.z()) {
      const double sz = HermiteCrossing(prev.pos, prev.vel, ball.pos, ball.vel, dt, 2, shot.goal.z());
      out->landing = HermiteAt(prev.pos, prev.vel, ball.pos, ball.vel, dt, sz).head<2>();
      out->flight_time = (k + sz) * dt;
      landed = true;
    }
  }
  out->landing_error = landed ? (out->landing - target).norm() : kInf;
  return finish(HittingStatus::kOk);
}

}  // namespace ttbot::planning
