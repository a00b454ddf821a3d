#include "sim/world/ball_simulator.h"

#include <algorithm>
#include <cassert>
#include <cmath>
#include <limits>

#include "models/ball_contact.h"
#include "models/ball_flight.h"
#include "sim/shared_models.h"

namespace ttbot::sim {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

// Exact signed distance of point p from the box [lo, hi]; `n` is the outward unit normal of
// the closest feature (face, edge or corner).
double BoxDistance(const Eigen::Vector3d& p, const Eigen::Vector3d& lo, const Eigen::Vector3d& hi,
                   Eigen::Vector3d* n) {
  const Eigen::Vector3d q = p.cwiseMax(lo).cwiseMin(hi);
  const Eigen::Vector3d diff = p - q;
  const double len2 = diff.squaredNorm();
  if (len2 > 0.0) {
    const double len = std::sqrt(len2);
    *n = diff / len;
    return len;
  }
  // Inside: the nearest face.
  double best = kInf;
  for (int k = 0; k < 3; ++k) {
    const double to_lo = p[k] - lo[k], to_hi = hi[k] - p[k];
    if (to_lo < best) { best = to_lo; *n = -Eigen::Vector3d::Unit(k); }
    if (to_hi < best) { best = to_hi; *n = Eigen::Vector3d::Unit(k); }
  }
  return -best;
}

// Exact signed distance of the local point q from the solid cylinder |z| ≤ h, ρ ≤ R (axis z);
// `n` is the local outward normal of the closest feature.
double CylinderDistance(const Eigen::Vector3d& q, double radius, double half_height,
                        Eigen::Vector3d* n) {
  const double rho = std::hypot(q.x(), q.y());
  const Eigen::Vector2d radial = rho > 0.0 ? Eigen::Vector2d(q.x() / rho, q.y() / rho)
                                           : Eigen::Vector2d(1.0, 0.0);
  const double dr = rho - radius;
  const double dz = std::abs(q.z()) - half_height;
  const double sz = q.z() >= 0.0 ? 1.0 : -1.0;
  if (dr > 0.0 && dz > 0.0) {  // closest to the rim edge
    const double len = std::hypot(dr, dz);
    *n << radial.x() * dr / len, radial.y() * dr / len, sz * dz / len;
    return len;
  }
  if (dr > dz) {  // rim side (outside or inside)
    *n << radial.x(), radial.y(), 0.0;
    return dr;
  }
  *n << 0.0, 0.0, sz;  // flat face
  return dz;
}

}  // namespace

// Cubic Hermite interpolation of the ball centre between the two RK4 end states of a sweep;
// its error against the integrated path is O(T⁵), far below kHitTolerance for T ≤ a few ms.
struct BallSimulator::Path {
  Eigen::Vector3d p0, v0, p1, v1;
  double T;
  Eigen::Vector3d At(double tau) const {
    if (T <= 0.0) return p0;
    const double s = tau / T, s2 = s * s, s3 = s2 * s;
    return (2 * s3 - 3 * s2 + 1) * p0 + (s3 - 2 * s2 + s) * T * v0 + (-2 * s3 + 3 * s2) * p1 +
           (s3 - s2) * T * v1;
  }
};

BallSimulator::BallSimulator(const TableConfig& table, const RacketGeometry& racket)
    : table_(table), racket_(racket) {
  table_lo_ << -table.half_length(), -table.half_width(), table.height - table.thickness;
  table_hi_ << table.half_length(), table.half_width(), table.height;
  net_lo_ << -0.5 * table.net_thickness, -table.net_half_width(), table.height;
  net_hi_ << 0.5 * table.net_thickness, table.net_half_width(), table.net_top();
}

double BallSimulator::StaticDistance(ContactEvent::Kind kind, const Eigen::Vector3d& pos,
                                     Eigen::Vector3d* normal) const {
  switch (kind) {
    case ContactEvent::kTable: return BoxDistance(pos, table_lo_, table_hi_, normal) - coeffs_.radius;
    case ContactEvent::kNet: return BoxDistance(pos, net_lo_, net_hi_, normal) - coeffs_.radius;
    default: *normal = Eigen::Vector3d::UnitZ(); return pos.z() - coeffs_.radius;
  }
}

void BallSimulator::RacketPose(int i, double t, Eigen::Vector3d* c, Eigen::Quaterniond* q) const {
  const RacketStep& r = racket_steps_[i];
  const double s = dt_ > 0.0 ? t / dt_ : 0.0;
  *c = r.c0 + s * r.dc;
  *q = r.q0.slerp(s, r.q1);
}

double BallSimulator::Distance(int obj, const Eigen::Vector3d& pos, double t,
                               Eigen::Vector3d* normal, Eigen::Vector3d* surface_velocity) const {
  if (obj < kNumStatic) {
    if (surface_velocity) surface_velocity->setZero();
    return StaticDistance(static_cast<ContactEvent::Kind>(obj), pos, normal);
  }
  const int i = obj - kNumStatic;
  Eigen::Vector3d c;
  Eigen::Quaterniond q;
  RacketPose(i, t, &c, &q);
  Eigen::Vector3d n_local;
  const double d = CylinderDistance(q.conjugate() * (pos - c), racket_.radius,
                                    racket_.half_thickness, &n_local) - coeffs_.radius;
  *normal = q * n_local;
  if (surface_velocity) {
    const Eigen::Vector3d contact = pos - coeffs_.radius * *normal;
    *surface_velocity = RigidPointVelocity(rackets_[i].velocity, rackets_[i].angular_velocity, c, contact);
  }
  return d;
}

int BallSimulator::Step(double dt, const RacketMotion* rackets, int n_rackets,
                        ContactEvent* events, int max_events) {
  assert(dt > 0.0 && n_rackets >= 0 && n_rackets <= kMaxRackets);
  rackets_ = rackets;
  n_rackets_ = std::min(n_rackets, kMaxRackets);
  dt_ = dt;
  // Bound on the speed of any point of each racket disc under the interpolated motion.
  const double reach = std::hypot(racket_.radius, racket_.half_thickness);
  for (int i = 0; i < n_rackets_; ++i) {
    RacketStep& r = racket_steps_[i];
    r.c0 = rackets[i].center0;
    r.dc = rackets[i].center1 - rackets[i].center0;
    r.q0 = rackets[i].orient0.normalized();
    r.q1 = rackets[i].orient1.normalized();
    r.speed_bound = (r.dc.norm() + r.q0.angularDistance(r.q1) * reach) / dt;
  }
  const int n_objects = kNumStatic + n_rackets_;

  int n_written = 0;
  bool resting = false;
  double t = 0.0;
  for (int pass = 0; pass < kMaxPasses && t < dt; ++pass) {
    const double T = dt - t;
    BallState end = state_;
    FlightStepRk4(coeffs_, T, &end);
    const Path path{state_.pos, state_.vel, end.pos, end.vel, T};
    // The speed along a path whose acceleration barely changes is at most the larger end
    // speed; the velocity change is a margin for the change of acceleration.
    const double ball_bound = 1.05 * std::max(state_.vel.norm(), end.vel.norm()) +
                              (end.vel - state_.vel).norm() + 1e-6;

    double first = T;  // earliest time of impact or split found so far
    int first_obj = -1;
    for (int obj = 0; obj < n_objects; ++obj) {
      Eigen::Vector3d n, vs;
      double d = Distance(obj, state_.pos, t, &n, &vs);
      if (d <= kSkin && n.dot(state_.vel - vs) >= -kRestingSpeed) {
        resting = true;  // resting on it or leaving it: resolved by ProjectOut below
        continue;
      }
      const double bound = ball_bound + (obj < kNumStatic ? 0.0 : racket_steps_[obj - kNumStatic].speed_bound);
      double tau = 0.0;
      bool hit = false;
      for (int k = 0; k < kMaxAdvance; ++k) {
        if (d <= kHitTolerance) { hit = true; break; }
        tau += d / bound;
        if (tau >= first) break;
        d = Distance(obj, path.At(tau), t + tau, &n, nullptr);
      }
      if (tau < first) {
        // A hit, or the iteration cap at a grazing approach: split the step there (safe, since
        // advancement never passes a contact) and sweep again from that state.
        first = tau;
        first_obj = hit ? obj : -1;
        if (!hit) resting = true;
      }
    }
    if (first >= T) {
      state_ = end;
      t = dt;
      break;
    }
    FlightStepRk4(coeffs_, first, &state_);
    t += first;
    if (first_obj < 0) continue;

    Eigen::Vector3d n, vs;
    Distance(first_obj, state_.pos, t, &n, &vs);
    ContactSurface surface;
    surface.normal = n;
    surface.point_velocity = vs;
    ContactEvent::Kind kind = ContactEvent::kRacket;
    switch (first_obj) {
      case 0: kind = ContactEvent::kTable; surface.restitution = coeffs_.table_restitution; surface.friction = coeffs_.table_friction; break;
      case 1: kind = ContactEvent::kNet; surface.restitution = coeffs_.net_restitution; surface.friction = coeffs_.net_friction; break;
      case 2: kind = ContactEvent::kFloor; surface.restitution = coeffs_.floor_restitution; surface.friction = coeffs_.floor_friction; break;
      default: surface.restitution = coeffs_.racket_restitution; surface.friction = coeffs_.racket_friction; break;
    }
    if (-n.dot(state_.vel - vs) < kRestingSpeed) surface.restitution = 0.0;
    const ContactResult r = ApplyBallContact(surface, coeffs_.mass, coeffs_.radius, &state_);
    if (!r.applied) continue;
    if (n_written < max_events) {
      ContactEvent& e = events[n_written++];
      e.kind = kind;
      e.racket_id = kind == ContactEvent::kRacket ? rackets[first_obj - kNumStatic].id : -1;
      e.time_in_step = t;
      e.pos = state_.pos;
      e.normal = n;
      e.normal_speed_in = r.normal_speed_in;
      e.normal_speed_out = n.dot(state_.vel - vs);
      e.sliding = r.sliding;
    } else {
      ++dropped_events_;
    }
  }
  if (t < dt) {  // passes exhausted (many contacts in one step): finish in free flight
    FlightStepRk4(coeffs_, dt - t, &state_);
    resting = true;
  }
  if (resting) ProjectOut(dt);
  return n_written;
}

void BallSimulator::ProjectOut(double t) {
  for (int obj = 0; obj < kNumStatic + n_rackets_; ++obj) {
    Eigen::Vector3d n, vs;
    const double d = Distance(obj, state_.pos, t, &n, &vs);
    if (d >= 0.0) continue;
    if (d < -1e-3) ++deep_penetrations_;
    state_.pos -= d * n;
    const double u_n = n.dot(state_.vel - vs);
    if (u_n < 0.0) state_.vel -= u_n * n;
  }
}

}  // namespace ttbot::sim
