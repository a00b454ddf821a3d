#include "prediction/striking_database.h"

#include <cmath>
#include <stdexcept>

#include "prediction/kernel_exp.h"
#include "prediction/kernel_ratio_sums.h"

namespace ttbot::prediction {

void StrikingDatabaseConfig::Check() const {
  if (capacity < 1) throw std::invalid_argument("striking database: capacity (U_N) must be >= 1");
  if (!(sigma_h_inv2.array() > 0).all() || !sigma_h_inv2.allFinite())
    throw std::invalid_argument("striking database: sigma_h_inv2 (the diagonal of Sigma_h) must be finite and > 0");
  if (!(gamma >= 0) || !std::isfinite(gamma)) throw std::invalid_argument("striking database: gamma must be finite and >= 0");
}

StrikingDatabase::StrikingDatabase(const StrikingDatabaseConfig& config)
    : config_(config),
      pos_(config.capacity, 3),
      scaled_(config.capacity, 3),
      reward_(config.capacity),
      centered_reward_(config.capacity),
      kernel_scratch_(static_cast<std::size_t>(KernelScratchSize(config.capacity))) {
  config_.Check();
  scale_ = (0.5 * config_.sigma_h_inv2.array()).sqrt();
  pos_.setZero();
  scaled_.setZero();
  reward_.setZero();
  centered_reward_.setZero();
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
    scaled_.row(static_cast<Eigen::Index>(i)) = (entries[i].pos.array() * scale_).transpose();
    reward_[static_cast<Eigen::Index>(i)] = entries[i].reward;
  }
  n_ = static_cast<int>(entries.size());
  // The kernel sums weigh R^i − R̄ (kernel_ratio_sums.h): their single-precision rounding then
  // scales with the rewards' spread, not their size, and one entry, or equal rewards, give μ = R̄ exactly.
  reward_mean_ = n_ > 0 ? reward_.head(n_).mean() : 0.0;
  centered_reward_.head(n_) = reward_.head(n_) - reward_mean_;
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
  qx_[0] = p[0] * scale_[0];
  qy_[0] = p[1] * scale_[1];
  qz_[0] = p[2] * scale_[2];
  StrikingEstimate e;
  EvaluateScaled(1, &e);
  return e;
}

void StrikingDatabase::EvaluateSet(const StrikingPointSet& set, StrikingEstimate* out) const {
  for (int j = 0; j < set.size; ++j) {
    qx_[j] = set.points[j].pos[0] * scale_[0];
    qy_[j] = set.points[j].pos[1] * scale_[1];
    qz_[j] = set.points[j].pos[2] * scale_[2];
  }
  EvaluateScaled(set.size, out);
}

void StrikingDatabase::EvaluateScaled(int m, StrikingEstimate* out) const {
  const double fill = static_cast<double>(n_) / config_.capacity;
  const double a = 1.0 - fill;
  if (n_ == 0) {  // the paper's empty database: every estimated reward 1, c = 0
    for (int j = 0; j < m; ++j) out[j] = {1.0, 0.0, config_.gamma * a * a};
    return;
  }
  const KernelEntries entries{scaled_.col(0).data(), scaled_.col(1).data(), scaled_.col(2).data(), centered_reward_.data(), n_};
  KernelRatioSums(entries, qx_.data(), qy_.data(), qz_.data(), m, kernel_scratch_.data(), mu_.data(), log_max_.data());
  ExpNonPositive(log_max_.data(), m);  // c = max_i f = e^{max g} (eq. 5), 0 below e^−708
  for (int j = 0; j < m; ++j) {
    const double c = log_max_[j], b = 1.0 - c;
    // Where every kernel value underflows (c = 0) nothing is near enough to say anything: mu = 1,
    // as for the empty database.
    out[j] = {c > 0 ? reward_mean_ + mu_[j] : 1.0, c, config_.gamma * a * a * b * b};
  }
}

}  // namespace ttbot::prediction
