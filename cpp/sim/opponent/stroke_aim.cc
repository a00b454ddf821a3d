#include "sim/opponent/stroke_aim.h"

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>

namespace ttbot::sim {

namespace {
// The aim's own flight model: the robot's, at 4 ms RK4 steps (~1e-6 m at the plane; half the cost).
prediction::PredictionConfig AimConfig(prediction::PredictionConfig c) {
  c.dt = std::max(c.dt, 0.004);
  c.substeps = 1;
  return c;
}
}  // namespace

StrokeAim::StrokeAim(const prediction::PredictionConfig& robot_side, const planning::HittingStateConfig& contact,
                     const models::TableConfig& table, const models::RacketGeometry& racket)
    : config_(AimConfig(robot_side)),
      predictor_(config_),
      contact_(contact, table, racket),
      racket_(racket),
      ball_radius_(contact.nominal.radius),
      scratch_(std::make_unique<prediction::FlightPrediction>()) {}

StrokeAim::~StrokeAim() = default;

bool StrokeAim::Residual(const Eigen::Vector3d& p, const Eigen::Vector3d& v_in, const Eigen::Vector3d& w_in,
                         const Eigen::Vector3d& v, const Eigen::Vector2d& target, double bounce_x, Eigen::Vector3d* r,
                         Eigen::Vector3d* w_out) const {
  Eigen::Vector3d n;
  double s = 0, res = 0;
  if (!contact_.InvertContact(v_in, w_in, v, &n, &s, w_out, &res)) w_out->setZero();
  prediction::BallSample start;
  start.pos = p;
  start.vel = v;
  start.spin = *w_out;
  predictor_.Predict(start, scratch_.get());
  const prediction::FlightPrediction& f = *scratch_;
  if (!f.valid || f.robot_bounce < 0) return false;
  const prediction::BallSample& c = f.crossing;
  *r = Eigen::Vector3d(c.pos.y() - target.x(), c.pos.z() - target.y(), f.bounces[f.robot_bounce].in.pos.x() - bounce_x);
  return true;
}

bool StrokeAim::Solve(const Eigen::Vector3d& p, const Eigen::Vector3d& v_in, const Eigen::Vector3d& w_in,
                      const Eigen::Vector2d& target, double bounce_x, AimResult* out,
                      const Eigen::Vector3d* guess) const {
  *out = AimResult{};
  const double g = config_.ball.gravity;
  const double x_h = config_.hitting_plane_x;
  // Drag-free start: straight at the bounce point on the line to the target, ~7 m/s along x.
  const double frac = (p.x() - bounce_x) / (p.x() - x_h);
  const Eigen::Vector3d bounce(bounce_x, p.y() + frac * (target.x() - p.y()), config_.table.height + ball_radius_);
  const double T = (p.x() - bounce_x) / 7.0;
  Eigen::Vector3d v = (bounce - p) / T;
  v.z() += 0.5 * g * T;

  Eigen::Vector3d r, w;
  if (guess && Residual(p, v_in, w_in, *guess, target, bounce_x, &r, &w)) {
    v = *guess;
  } else if (!Residual(p, v_in, w_in, v, target, bounce_x, &r, &w)) {
    // Lift the start until the flight clears the net and bounces where it should.
    bool found = false;
    for (int k = 0; k < 8 && !found; ++k) {
      v.z() += 0.3;
      found = Residual(p, v_in, w_in, v, target, bounce_x, &r, &w);
    }
    if (!found) return false;
  }
  constexpr double kStep = 1e-4;  // [m/s] forward difference
  for (int it = 0; it < max_iterations; ++it) {
    out->iterations = it + 1;
    if (r.norm() <= tolerance) break;
    Eigen::Matrix3d J;
    bool ok = true;
    for (int k = 0; k < 3 && ok; ++k) {
      Eigen::Vector3d vk = v, rk, wk;
      vk[k] += kStep;
      ok = Residual(p, v_in, w_in, vk, target, bounce_x, &rk, &wk);
      J.col(k) = (rk - r) / kStep;
    }
    if (!ok) return false;
    const Eigen::Vector3d dv = J.fullPivLu().solve(-r);
    if (!dv.allFinite()) return false;
    double lambda = 1.0;
    bool moved = false;
    for (int half = 0; half < 6 && !moved; ++half, lambda *= 0.5) {
      Eigen::Vector3d vn = v + lambda * dv, rn, wn;
      if (Residual(p, v_in, w_in, vn, target, bounce_x, &rn, &wn) && rn.norm() < r.norm()) {
        v = vn;
        r = rn;
        w = wn;
        moved = true;
      }
    }
    if (!moved) break;
  }
  out->residual = r.norm();
  if (!(out->residual <= accept)) return false;

  double s = 0, res = 0;
  Eigen::Vector3d n;
  if (!contact_.InvertContact(v_in, w_in, v, &n, &s, &w, &res)) return false;
  out->ok = true;
  out->ball_velocity = v;
  out->ball_spin = w;
  out->normal = n;
  out->racket_velocity = s * n;
  out->racket_center = p - (ball_radius_ + racket_.half_thickness) * n;
  // The final flight, for the record.
  Eigen::Vector3d rr, ww;
  Residual(p, v_in, w_in, v, target, bounce_x, &rr, &ww);
  out->crossing = scratch_->crossing.pos;
  out->crossing_time = scratch_->crossing.t;
  out->bounce_x = scratch_->bounces[scratch_->robot_bounce].in.pos.x();
  return true;
}

}  // namespace ttbot::sim
