#include "prediction/striking_database.h"

#include <cmath>
#include <stdexcept>

#include "prediction/kernel_exp.h"
#include "prediction/kernel_sums.h"

namespace ttbot::prediction {

void StrikingDatabaseConfig::Check() const {
  if (capacity < 1) throw std::invalid_argument("striking database: capacity (U_N) must be >= 1");
  if (!(sigma_h_inv2.array() > 0).all() || !sigma_h_inv2.allFinite())
    throw std::invalid_argument("striking database: sigma_h_inv2 (the diagonal of Sigma_h) must be finite and > 0");
  if (!(gamma >= 0) || !std::isfinite(gamma)) throw std::invalid_argument("striking database: gamma must be finite and >= 0");
}

StrikingDatabase::StrikingDatabase(const StrikingDatabaseConfig& config)
    : config_(config), pos_(config.capacity, 3), reward_(config.capacity), f_(config.capacity) {
  config_.Check();
  pos_.setZero();
  reward_.setZero();
}

bool StrikingDatabase::Set(const std::vector<StrikingEntry>& entries, std::string* reason) {
  if (static_cast<int>(entries.size()) > config_.capacity) {
    if (reason) *reason = std::to_string(entries.size()) + " entries, more than U_N = " + std::to_string(config_.capacity);
    return false;
  }
  for (std::size_t i = 0; i < entries.size(); ++i)
    if (!entries[i].pos.allFinite() || !std::isfinite(entries[i].reward)) {
      if (reason) *reason = "entry " + std::to_string(i) + " is not finite";
      return false;
    }
  for (std::size_t i = 0; i < entries.size(); ++i) {
    pos_.row(static_cast<Eigen::Index>(i)) = entries[i].pos.transpose().array();
    reward_[static_cast<Eigen::Index>(i)] = entries[i].reward;
  }
  n_ = static_cast<int>(entries.size());
  return true;
}

StrikingEntry StrikingDatabase::entry(int i) const {
  StrikingEntry e;
  e.pos = pos_.row(i).transpose().matrix();
  e.reward = reward_[i];
  return e;
}

double StrikingDatabase::Kernel(const Eigen::Vector3d& a, const Eigen::Vector3d& b) const {
  const Eigen::Array3d d = (a - b).array();
  return std::exp(-0.5 * (d * d * config_.sigma_h_inv2.array()).sum());
}

StrikingEstimate StrikingDatabase::Evaluate(const Eigen::Vector3d& p) const {
  StrikingEstimate e;
  const double fill = static_cast<double>(n_) / config_.capacity;
  if (n_ > 0) {
    // One vectorised pass (kernel_exp.h); zeros below its range, so that far from every entry
    // the sum is 0 (mu = 1).
    GaussianKernel(pos_.col(0).data(), pos_.col(1).data(), pos_.col(2).data(), n_, p.data(),
                   config_.sigma_h_inv2.data(), f_.data());
    const KernelSumsResult k = KernelSums(f_.data(), reward_.data(), n_);
    e.confidence = k.max;
    if (k.sum > 0) e.mu = k.weighted / k.sum;
  }
  const double a = 1.0 - fill, b = 1.0 - e.confidence;
  e.var = config_.gamma * a * a * b * b;
  return e;
}

}  // namespace ttbot::prediction
