#include "perception/constant_velocity_filter.h"

#include <cmath>
#include <stdexcept>
#include <string>

namespace ttbot::perception {

void ConstantVelocityFilterConfig::Check() const {
  auto fail = [](const char* field) {
    throw std::invalid_argument(std::string("ConstantVelocityFilterConfig.") + field + ": must be > 0");
  };
  if (!(measurement_sigma > 0)) fail("measurement_sigma");
  if (!(acceleration_density > 0)) fail("acceleration_density");
  if (!(initial_velocity_sigma > 0)) fail("initial_velocity_sigma");
  if (!(max_gap > 0)) fail("max_gap");
  if (!(gate > 0)) fail("gate");
}

ConstantVelocityFilter::ConstantVelocityFilter(const ConstantVelocityFilterConfig& config) : config_(config) {
  config_.Check();
}

void ConstantVelocityFilter::Start(double t, const Eigen::Vector3d& z) {
  initialized_ = true;
  t_ = t;
  p_ = z;
  v_.setZero();
  const double sz = config_.measurement_sigma, sv = config_.initial_velocity_sigma;
  P_ << sz * sz, 0, 0, sv * sv;
}

bool ConstantVelocityFilter::Update(double t, const Eigen::Vector3d& z) {
  const double dt = t - t_;
  if (!initialized_ || dt < 0 || dt > config_.max_gap) {
    Start(t, z);
    return false;
  }
  // Predict.
  Eigen::Matrix2d F;
  F << 1, dt, 0, 1;
  const double q = config_.acceleration_density;
  Eigen::Matrix2d Q;
  Q << q * dt * dt * dt / 3, q * dt * dt / 2, q * dt * dt / 2, q * dt;
  const Eigen::Vector3d p = p_ + dt * v_;
  const Eigen::Matrix2d P = F * P_ * F.transpose() + Q;
  // Update with H = [1 0].
  const Eigen::Vector3d innovation = z - p;
  if (innovation.norm() > config_.gate) {
    Start(t, z);
    return false;
  }
  const double S = P(0, 0) + config_.measurement_sigma * config_.measurement_sigma;
  const Eigen::Vector2d K = P.col(0) / S;
  p_ = p + K[0] * innovation;
  v_ = v_ + K[1] * innovation;
  // P ← (I − K H) P, symmetrised against round-off.
  Eigen::Matrix2d IKH = Eigen::Matrix2d::Identity();
  IKH(0, 0) -= K[0];
  IKH(1, 0) -= K[1];
  P_ = IKH * P;
  P_ = 0.5 * (P_ + P_.transpose()).eval();
  t_ = t;
  return true;
}

bool ConstantVelocityFilter::Predict(double t, Eigen::Vector3d* position) const {
  if (!initialized_ || t - t_ > config_.max_gap) return false;
  *position = p_ + (t - t_) * v_;
  return true;
}

double ConstantVelocityFilter::velocity_sigma() const { return std::sqrt(std::max(0.0, P_(1, 1))); }

}  // namespace ttbot::perception
