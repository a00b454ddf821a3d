#include "prediction/striking_reward.h"

#include <cmath>
#include <stdexcept>

namespace ttbot::prediction {

StrikingReward::StrikingReward(const StrikingRewardConfig& config)
    : config_(config), sigma_p_inv2_(config.sigma_p_inv2[0], config.sigma_p_inv2[1], config.sigma_p_inv2[2]) {
  if (!(config.alpha >= 0.0) || !(config.beta >= 0.0) || !(config.c_w > 0.0) ||
      !(config.weight_floor > 0.0 && config.weight_floor < 1.0) || !(sigma_p_inv2_ > 0.0).all())
    throw std::invalid_argument(
        "striking reward: need alpha, beta >= 0, c_w > 0, 0 < weight_floor < 1 and sigma_p_inv2 > 0");
}

void StrikingReward::Reset() {
  head_ = 0;
  count_ = 0;
  overwritten_ = 0;
}

void StrikingReward::AddSample(double t, const Eigen::Vector3d& ball_pos, const Eigen::Vector3d& ball_vel,
                               const Eigen::Vector3d& racket_pos, const Eigen::Vector3d& racket_vel) {
  if (!Counts(ball_vel, racket_vel)) return;
  const Eigen::Array3d d = (ball_pos - racket_pos).array();
  Sample s;
  s.t = t;
  s.f_p = std::exp(-0.5 * (d * d * sigma_p_inv2_).sum());                                    // eq. 12
  s.f_v = -ball_vel.dot(racket_vel) / std::sqrt(ball_vel.squaredNorm() * racket_vel.squaredNorm());  // eq. 13
  if (count_ < kCapacity) {
    ring_[(head_ + count_) % kCapacity] = s;
    ++count_;
  } else {
    ring_[head_] = s;
    head_ = (head_ + 1) % kCapacity;
    ++overwritten_;
  }
}

double StrikingReward::ClosestTime(double before) const {
  double best_t = std::numeric_limits<double>::quiet_NaN(), best_f = -1.0;
  for (int i = 0; i < count_; ++i) {
    const Sample& s = ring_[(head_ + i) % kCapacity];
    if (s.t <= before && s.f_p > best_f) best_f = s.f_p, best_t = s.t;
  }
  return best_t;
}

StrikingRewardValue StrikingReward::Evaluate(double t_h, double until) const {
  StrikingRewardValue v;
  v.t_h = t_h;
  double w_sum = 0.0, p_sum = 0.0, f_sum = 0.0;
  for (int i = 0; i < count_; ++i) {
    const Sample& s = ring_[(head_ + i) % kCapacity];
    if (s.t > until) continue;
    const double w = std::exp(-config_.c_w * std::abs(s.t - t_h));  // eq. 14
    if (w < config_.weight_floor) continue;
    w_sum += w;
    p_sum += w * s.f_p;
    f_sum += w * s.f_v;
    ++v.samples;
  }
  if (v.samples == 0) return v;
  v.reward_pos = p_sum / w_sum;  // eq. 10
  v.reward_vel = f_sum / w_sum;  // eq. 11
  v.reward = config_.alpha * v.reward_pos + config_.beta * v.reward_vel;  // eq. 15
  return v;
}

}  // namespace ttbot::prediction
