#pragma once
// A small Kalman filter for a 3-D point moving at nearly constant velocity (the racket centre's
// velocity, anticipation paper §III-A "velocity from a small filter"). State per axis [p, v];
// discrete white-noise-acceleration model (Bar-Shalom, Li & Kirubarajan §6.2.2) with spectral
// density q:
//   F = [1 Δt; 0 1],   Q = q [Δt³/3  Δt²/2; Δt²/2  Δt],   z = p + noise (σ_z).
// The axes share the noise model and so the 2×2 covariance; one covariance serves all three.
// The filter restarts at the measurement after a gap longer than max_gap or an innovation
// larger than `gate` (a new stroke, or a lost and re-found racket). Allocation-free.

#include <Eigen/Core>

#include "common/serialize.h"

namespace ttbot::perception {

struct ConstantVelocityFilterConfig {
  double measurement_sigma = 0.004;      ///< [m]
  double acceleration_density = 30.0;    ///< q [m²/s³]
  double initial_velocity_sigma = 3.0;   ///< [m/s]
  double max_gap = 0.1;                  ///< [s]
  double gate = 0.25;                    ///< innovation that restarts the filter [m]

  template <class A> void Serialize(A* a) {
    using common::Limits;
    a->Visit("measurement_sigma", &measurement_sigma, "noise of a measured position [m]", Limits::Range(1e-6, 1));
    a->Visit("acceleration_density", &acceleration_density, "white-acceleration spectral density q [m^2/s^3]", Limits::Range(1e-9, 1e6));
    a->Visit("initial_velocity_sigma", &initial_velocity_sigma, "velocity uncertainty at a (re)start [m/s]", Limits::Range(1e-6, 100));
    a->Visit("max_gap", &max_gap, "longest time between measurements before a restart [s]", Limits::Range(1e-4, 10));
    a->Visit("gate", &gate, "innovation that restarts the filter [m]", Limits::Range(1e-4, 10));
  }
  /// Throws std::invalid_argument naming the field out of range.
  void Check() const;
};

class ConstantVelocityFilter {
 public:
  explicit ConstantVelocityFilter(const ConstantVelocityFilterConfig& config = {});

  void Reset() { initialized_ = false; }
  /// Adds the measurement z taken at t; returns false when it (re)started the filter there.
  bool Update(double t, const Eigen::Vector3d& z);
  /// Position predicted at t (no update); false before the first measurement or after max_gap.
  bool Predict(double t, Eigen::Vector3d* position) const;

  bool initialized() const { return initialized_; }
  double time() const { return t_; }
  const Eigen::Vector3d& position() const { return p_; }
  const Eigen::Vector3d& velocity() const { return v_; }
  /// Standard deviation of each velocity component [m/s].
  double velocity_sigma() const;

 private:
  void Start(double t, const Eigen::Vector3d& z);

  ConstantVelocityFilterConfig config_;
  bool initialized_ = false;
  double t_ = 0;
  Eigen::Vector3d p_ = Eigen::Vector3d::Zero(), v_ = Eigen::Vector3d::Zero();
  Eigen::Matrix2d P_ = Eigen::Matrix2d::Identity();  // covariance of [p, v] on each axis
};

}  // namespace ttbot::perception
