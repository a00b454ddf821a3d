#pragma once
// A ball launcher ("ball gun") at the opponent's end, serving balls towards the robot.
//
// Each serve draws, in this order, from one Rng seeded at construction (deterministic per
// seed): the exit position p = mean + spread ⊙ ξ, the exit speed s, elevation el and azimuth
// az, the spin axis and magnitude, the ball's coefficients (BallModelConfig::Draw) and the
// interval to the next serve. ξ is U(−1, 1) per axis ("uniform") or N(0, 1) ("gaussian").
// The exit velocity in the world frame (x towards the opponent, the robot at x < 0) is
//   v = s (−cos el cos az, cos el sin az, sin el),
// i.e. az = 0 serves straight down the table towards the robot, az > 0 towards +y (the robot's
// left), el > 0 upwards. The spin is ω = |ω| â with â the configured axis tilted by a random
// angle up to spin_axis_spread about a random perpendicular direction. For a ball flying
// towards −x, â = (0, −1, 0) is topspin and (0, 1, 0) backspin.
//
// The defaults serve 6.2–6.8 m/s balls, 18° ± 1.5° up, with light topspin from x = 1.6 m,
// z = 1.0 m that clear the net, bounce once on the robot's half (x ≈ −0.75 m) and reach the
// robot's virtual hitting plane (x = −1.6 m) ~0.74 s after the serve near the top of their
// bounce (z ≈ 1.0 m), in the robot's forehand region (y ≈ −0.5 … −0.33 m).

#include <array>
#include <cstdint>
#include <string>

#include "common/enum_names.h"
#include "common/random.h"
#include "common/serialize.h"
#include "models/ball_model.h"
#include "sim/shared_models.h"
#include "sim/world/ball_model_config.h"

namespace ttbot::sim {

/// How the launcher's exit point is drawn.
enum class PositionDistribution { kUniform, kGaussian };
inline const auto& EnumNames(PositionDistribution) {
  static constexpr std::array<common::EnumName<PositionDistribution>, 2> k = {
      {{PositionDistribution::kUniform, "uniform"}, {PositionDistribution::kGaussian, "gaussian"}}};
  return k;
}

struct LauncherConfig {
  std::array<double, 3> position_mean = {1.6, 0.0, 1.0};  ///< exit point [m]
  std::array<double, 3> position_spread = {0.02, 0.05, 0.02};  ///< half-width or σ [m]
  PositionDistribution position_distribution = PositionDistribution::kUniform;
  double speed_mean = 6.5;            ///< [m/s]
  double speed_spread = 0.3;          ///< half-width [m/s], uniform
  double elevation_mean_deg = 18.0;   ///< [deg]
  double elevation_spread_deg = 1.5;  ///< half-width [deg], uniform
  double azimuth_mean_deg = -7.5;     ///< [deg], > 0 towards +y
  double azimuth_spread_deg = 1.5;    ///< half-width [deg], uniform
  std::array<double, 3> spin_axis = {0.0, -1.0, 0.0};  ///< world frame, normalised on use
  double spin_axis_spread_deg = 10.0;  ///< largest tilt of the axis [deg]
  double spin_mean = 40.0;            ///< |ω| [rad/s]
  double spin_spread = 20.0;          ///< half-width [rad/s], uniform
  double first_serve_time = 1.0;      ///< [s] after the launcher starts
  double serve_interval = 2.0;        ///< mean time between serves [s]
  double serve_interval_spread = 0.0; ///< half-width [s], uniform

  /// Spreads below their means, a non-zero spin axis. Throws std::invalid_argument.
  void Check() const;

  template <class A> void Serialize(A* a) {
    using common::Limits;
    a->Visit("position_mean", &position_mean, "mean exit point, world frame [m]", Limits::Range(-5.0, 5.0));
    a->Visit("position_spread", &position_spread, "per-axis half-width (uniform) or sigma (gaussian) of the exit point [m]", Limits::Range(0.0, 1.0));
    a->Visit("position_distribution", &position_distribution, "distribution of the exit point: uniform or gaussian");
    a->Visit("speed_mean", &speed_mean, "mean exit speed [m/s]", Limits::Range(0.5, 40.0));
    a->Visit("speed_spread", &speed_spread, "half-width of the exit speed [m/s]", Limits::Range(0.0, 10.0));
    a->Visit("elevation_mean_deg", &elevation_mean_deg, "mean exit elevation above horizontal [deg]", Limits::Range(-60.0, 80.0));
    a->Visit("elevation_spread_deg", &elevation_spread_deg, "half-width of the elevation [deg]", Limits::Range(0.0, 30.0));
    a->Visit("azimuth_mean_deg", &azimuth_mean_deg, "mean exit azimuth from -x, positive towards +y [deg]", Limits::Range(-60.0, 60.0));
    a->Visit("azimuth_spread_deg", &azimuth_spread_deg, "half-width of the azimuth [deg]", Limits::Range(0.0, 30.0));
    a->Visit("spin_axis", &spin_axis, "mean spin axis, world frame (0,-1,0) = topspin towards the robot", Limits::Range(-1.0, 1.0));
    a->Visit("spin_axis_spread_deg", &spin_axis_spread_deg, "largest random tilt of the spin axis [deg]", Limits::Range(0.0, 180.0));
    a->Visit("spin_mean", &spin_mean, "mean spin magnitude [rad/s] (launchers reach ~190)", Limits::Range(0.0, 700.0));
    a->Visit("spin_spread", &spin_spread, "half-width of the spin magnitude [rad/s]", Limits::Range(0.0, 300.0));
    a->Visit("first_serve_time", &first_serve_time, "time of the first serve [s]", Limits::AtLeast(0.0));
    a->Visit("serve_interval", &serve_interval, "mean time between serves [s]", Limits::Range(0.1, 60.0));
    a->Visit("serve_interval_spread", &serve_interval_spread, "half-width of the serve interval [s]", Limits::Range(0.0, 30.0));
  }
};

/// One serve: the ball as it leaves the launcher, its coefficients, and when.
struct Serve {
  double time = 0;  ///< [s] since the launcher started
  BallState state;
  BallCoefficients coefficients;
};

class BallLauncher {
 public:
  /// Throws std::invalid_argument for a spread larger than its mean (speed, spin, interval)
  /// or a zero spin axis.
  BallLauncher(const LauncherConfig& config, const BallModelConfig& ball, uint64_t seed);
  /// Same with the default BallModelConfig.
  BallLauncher(const LauncherConfig& config, uint64_t seed);

  /// The next serve; serve times increase by serve_interval ± serve_interval_spread.
  Serve NextServe();

  const LauncherConfig& config() const { return config_; }

 private:
  LauncherConfig config_;
  BallModelConfig ball_;
  common::Rng rng_;
  double next_time_;
};

}  // namespace ttbot::sim
