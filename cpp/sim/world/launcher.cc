#include "sim/world/launcher.h"

#include <cmath>
#include <stdexcept>

namespace ttbot::sim {
namespace {
constexpr double kDeg = M_PI / 180.0;
}

BallLauncher::BallLauncher(const LauncherConfig& config, const BallModelConfig& ball, uint64_t seed)
    : config_(config), ball_(ball), rng_(seed), next_time_(config.first_serve_time) {
  config_.Check();
}

void LauncherConfig::Check() const {
  if (speed_spread > speed_mean) throw std::invalid_argument("speed_spread exceeds speed_mean");
  if (spin_spread > spin_mean) throw std::invalid_argument("spin_spread exceeds spin_mean");
  if (serve_interval_spread >= serve_interval)
    throw std::invalid_argument("serve_interval_spread must be below serve_interval");
  if (Eigen::Vector3d(spin_axis.data()).norm() < 1e-9) throw std::invalid_argument("spin_axis is zero");
}

BallLauncher::BallLauncher(const LauncherConfig& config, uint64_t seed)
    : BallLauncher(config, BallModelConfig{}, seed) {}

Serve BallLauncher::NextServe() {
  const LauncherConfig& c = config_;
  Serve s;
  const bool gaussian = c.position_distribution == PositionDistribution::kGaussian;
  for (int k = 0; k < 3; ++k) {
    const double xi = gaussian ? rng_.Normal() : rng_.Uniform(-1.0, 1.0);
    s.state.pos[k] = c.position_mean[k] + c.position_spread[k] * xi;
  }
  const double speed = c.speed_mean + c.speed_spread * rng_.Uniform(-1.0, 1.0);
  const double el = (c.elevation_mean_deg + c.elevation_spread_deg * rng_.Uniform(-1.0, 1.0)) * kDeg;
  const double az = (c.azimuth_mean_deg + c.azimuth_spread_deg * rng_.Uniform(-1.0, 1.0)) * kDeg;
  s.state.vel = speed * Eigen::Vector3d(-std::cos(el) * std::cos(az), std::cos(el) * std::sin(az), std::sin(el));

  // Tilt the axis by an angle up to the spread about a random direction perpendicular to it.
  const Eigen::Vector3d axis = Eigen::Vector3d(c.spin_axis.data()).normalized();
  const Eigen::Vector3d u = axis.unitOrthogonal(), w = axis.cross(u);
  const double phi = rng_.Uniform(0.0, 2.0 * M_PI);
  const double tilt = c.spin_axis_spread_deg * kDeg * rng_.Uniform(0.0, 1.0);
  const Eigen::Vector3d perp = std::cos(phi) * u + std::sin(phi) * w;
  const Eigen::Vector3d tilted = std::cos(tilt) * axis + std::sin(tilt) * perp;
  const double magnitude = c.spin_mean + c.spin_spread * rng_.Uniform(-1.0, 1.0);
  s.state.spin = magnitude * tilted;

  s.coefficients = ball_.Draw(&rng_);
  s.time = next_time_;
  next_time_ += c.serve_interval + c.serve_interval_spread * rng_.Uniform(-1.0, 1.0);
  return s;
}

}  // namespace ttbot::sim
