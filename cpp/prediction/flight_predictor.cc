#include "prediction/flight_predictor.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "models/ball_contact.h"
#include "models/ball_flight.h"

namespace ttbot::prediction {
namespace {

constexpr double kRootTolerance = 1e-12;  // [m] residual of a crossing
constexpr int kMaxRootIterations = 40;

BallSample ToSample(double t, const models::BallState& s) { return BallSample{t, s.pos, s.vel, s.spin}; }

}  // namespace

bool WorkspaceConfig::Contains(const Eigen::Vector3d& p) const {
  if (shape == WorkspaceShape::kSphere) return (p - Eigen::Vector3d(sphere_center.data())).squaredNorm() <= sphere_radius * sphere_radius;
  for (int k = 0; k < 3; ++k)
    if (p[k] < box_min[k] || p[k] > box_max[k]) return false;
  return true;
}

double WorkspaceConfig::MinX() const { return shape == WorkspaceShape::kSphere ? sphere_center[0] - sphere_radius : box_min[0]; }

void WorkspaceConfig::Check() const {
  for (int k = 0; k < 3; ++k)
    if (!(box_min[k] < box_max[k]))
      throw std::invalid_argument("box_min[" + std::to_string(k) + "] must be below box_max[" + std::to_string(k) + "]");
}

void PredictionConfig::Check() const {
  workspace.Check();
  if (std::ceil(horizon / dt - 1e-9) > FlightPrediction::kMaxSamples - 1)
    throw std::invalid_argument("horizon / dt exceeds FlightPrediction::kMaxSamples - 1 = " +
                                std::to_string(FlightPrediction::kMaxSamples - 1) + " samples");
}

const char* StopName(FlightPrediction::Stop stop) {
  switch (stop) {
    case FlightPrediction::Stop::kHorizon: return "horizon";
    case FlightPrediction::Stop::kPassed: return "passed";
    case FlightPrediction::Stop::kFloor: return "floor";
    case FlightPrediction::Stop::kNet: return "net";
    case FlightPrediction::Stop::kTooManyBounces: return "too_many_bounces";
  }
  return "?";
}

FlightPredictor::FlightPredictor(const PredictionConfig& config) : config_(config), model_(config.ball) {
  config_.Check();
  if (!config_.use_magnus) model_.k_magnus = 0.0;
  passed_x_ = std::min(config_.hitting_plane_x, config_.workspace.MinX());
  // The small slack keeps horizon = k dt from adding a step to rounding.
  n_steps_ = static_cast<int>(std::ceil(config_.horizon / config_.dt - 1e-9));
}

void FlightPredictor::Advance(double len, models::BallState* s) const {
  const int n = config_.substeps;
  const double h = len / n;
  for (int i = 0; i < n; ++i) models::FlightStepRk4(model_, h, s);
}

double FlightPredictor::FindCrossing(const models::BallState& s, double len, int axis, double target,
                                     models::BallState* at) const {
  // Safeguarded Newton on g(τ) = p_axis(τ) − target with g'(τ) = v_axis(τ); the bracket
  // [lo, hi] keeps the sign change, a step leaving it bisects. The first guess is the linear
  // interpolation of the end points, exact when the motion along `axis` is uniform.
  models::BallState end = s;
  Advance(len, &end);
  const double g0 = s.pos[axis] - target, g1 = end.pos[axis] - target;
  double lo = 0.0, hi = len;
  double tau = (g0 == g1) ? len : std::clamp(len * g0 / (g0 - g1), 0.0, len);
  for (int it = 0; it < kMaxRootIterations; ++it) {
    *at = s;
    Advance(tau, at);
    const double g = at->pos[axis] - target;
    if (std::abs(g) <= kRootTolerance) break;
    if ((g > 0.0) == (g0 > 0.0)) lo = tau; else hi = tau;
    const double slope = at->vel[axis];
    double next = slope != 0.0 ? tau - g / slope : 0.5 * (lo + hi);
    if (!(next > lo && next < hi)) next = 0.5 * (lo + hi);
    if (hi - lo <= 1e-15) break;
    tau = next;
  }
  return tau;
}

void FlightPredictor::Predict(const BallSample& start, FlightPrediction* out) const {
  using Stop = FlightPrediction::Stop;
  const PredictionConfig& c = config_;
  const double r = c.ball.radius;
  const double table_top = c.table.height + r;  // centre height at contact
  const double x_h = c.hitting_plane_x;

  out->n_samples = 0;
  out->n_bounces = 0;
  out->robot_bounce = -1;
  out->towards_robot = start.vel.x() < 0.0;
  out->crossed_plane = false;
  out->crossing_sample = -1;
  out->valid = false;
  out->stop = Stop::kHorizon;

  models::BallState s{start.pos, start.vel, start.spin};
  out->samples[out->n_samples++] = ToSample(start.t, s);
  bool robot_bounce_twice = false;  // a second robot-half bounce before the plane

  for (int i = 0; i < n_steps_; ++i) {
    const double t_i = start.t + i * c.dt;
    double done = 0.0;  // time into this interval
    bool stop = false;
    // One interval, split at table bounces into segments of free flight.
    for (;;) {
      const double len = c.dt - done;
      models::BallState e = s;
      Advance(len, &e);
      double seg = len;
      models::BallState seg_end = e;
      bool contact = false;
      if (s.pos.z() >= table_top - kRootTolerance && e.pos.z() < table_top) {
        models::BallState at;
        const double tau = FindCrossing(s, len, 2, table_top, &at);
        if (std::abs(at.pos.x()) <= c.table.half_length() && std::abs(at.pos.y()) <= c.table.half_width()) {
          contact = true;
          seg = tau;
          seg_end = at;
        }
      }
      // Plane and net crossings inside the free-flight segment [s, seg_end].
      if (!out->crossed_plane && s.pos.x() > x_h && seg_end.pos.x() <= x_h) {
        models::BallState at;
        const double tau = FindCrossing(s, seg, 0, x_h, &at);
        out->crossed_plane = true;
        out->crossing = ToSample(t_i + done + tau, at);
        out->crossing_sample = i;
      }
      if ((s.pos.x() > 0.0) != (seg_end.pos.x() > 0.0)) {
        models::BallState at;
        FindCrossing(s, seg, 0, 0.0, &at);
        if (at.pos.z() < c.table.net_top() + r && std::abs(at.pos.y()) < c.table.net_half_width() + r) {
          out->stop = Stop::kNet;
          s = at;
          stop = true;
          break;
        }
      }
      if (!contact) {
        s = e;
        break;
      }
      const BallSample in = ToSample(t_i + done + seg, seg_end);
      models::ContactSurface table;  // normal +z, static
      table.restitution = c.ball.table_restitution;
      table.friction = c.ball.table_friction;
      if (!models::ApplyBallContact(table, c.ball.mass, r, &seg_end).applied) {
        // Not approaching (e.g. the zero-length rest of an interval that ended on a bounce,
        // started within the root tolerance below the surface): no impulse, no bounce.
        s = e;
        break;
      }
      TableBounce& b = out->bounces[out->n_bounces++];
      b.in = in;
      b.out = ToSample(b.in.t, seg_end);
      b.robot_half = seg_end.pos.x() < 0.0;
      b.next_sample = i + 1;
      if (b.robot_half && !out->crossed_plane) {
        if (out->robot_bounce < 0) out->robot_bounce = out->n_bounces - 1;
        else robot_bounce_twice = true;
      }
      s = seg_end;
      done += seg;
      if (out->n_bounces == FlightPrediction::kMaxBounces) {
        out->stop = Stop::kTooManyBounces;
        stop = true;
        break;
      }
    }
    if (stop) break;  // samples stay on the grid: the partial interval adds none
    out->samples[out->n_samples++] = ToSample(start.t + (i + 1) * c.dt, s);
    if (out->crossed_plane && s.pos.x() < passed_x_) {
      out->stop = Stop::kPassed;
      break;
    }
    if (s.pos.z() < r) {
      out->stop = Stop::kFloor;
      break;
    }
  }
  out->valid = out->towards_robot && out->crossed_plane && out->robot_bounce >= 0 && !robot_bounce_twice;
}

}  // namespace ttbot::prediction
