#include "sim/world/stroke_judge.h"

#include <cmath>

namespace ttbot::sim {

StrokeJudge::StrokeJudge(const TableConfig& table, const StrokeRewardConfig& config, double ball_radius)
    : table_(table), config_(config), ball_radius_(ball_radius) {
  Reset();
}

void StrokeJudge::Reset() {
  out_ = StrokeOutcome{};
  required_.setZero();
  ball_vel_after_hit_.setZero();
  have_prev_ = false;
  crossed_ = false;
  head_ = 0;
  count_ = 0;
  dropped_ = 0;
}

void StrokeJudge::SetRequiredBallVelocity(const Eigen::Vector3d& velocity) { required_ = velocity; }

void StrokeJudge::AddSample(double t, const Eigen::Vector3d& ball_pos, const Eigen::Vector3d& ball_vel,
                            const Eigen::Vector3d& racket_pos, const Eigen::Vector3d& racket_vel) {
  const double d = (ball_pos - racket_pos).norm();
  if (d < out_.min_distance) out_.min_distance = d, out_.min_distance_time = t;

  if (out_.hit && t >= out_.hit_time) {
    if (ball_vel_after_hit_.isZero(0.0)) ball_vel_after_hit_ = ball_vel;
    // First crossing of x = 0 towards the opponent after the hit (header comment).
    if (!crossed_ && have_prev_ && prev_ball_.x() < 0.0 && ball_pos.x() >= 0.0) {
      crossed_ = true;
      const double f = -prev_ball_.x() / (ball_pos.x() - prev_ball_.x());
      const Eigen::Vector3d c = prev_ball_ + f * (ball_pos - prev_ball_);
      out_.over_net = c.z() > table_.height &&
                      (c.z() > table_.net_top() || std::abs(c.y()) > table_.net_half_width());
    }
  }
  prev_ball_ = ball_pos;
  have_prev_ = true;

  if (out_.hit && t > out_.hit_time + config_.window) return;  // beyond the window: not needed
  Store({t, ball_pos, ball_vel, racket_pos, racket_vel});
}

void StrokeJudge::Store(const Sample& s) {
  if (count_ < kCapacity) {
    ring_[(head_ + count_) % kCapacity] = s;
    ++count_;
    return;
  }
  // Full: the oldest sample goes only if the reward window cannot need it.
  if (ring_[head_].t < CandidateHitTime() - config_.window) {
    ring_[head_] = s;
    head_ = (head_ + 1) % kCapacity;
  } else {
    ++dropped_;
  }
}

void StrokeJudge::OnContact(double t, Contact kind, const Eigen::Vector3d& ball_pos) {
  if (kind == Contact::kRobotRacket) {
    if (!out_.hit) out_.hit = true, out_.hit_time = t;
    return;
  }
  if (!out_.hit) return;  // contacts before the stroke (the serve's own bounce) do not count
  if (kind == Contact::kNet) out_.net_touched = true;
  if (kind == Contact::kTable && !out_.landed && ball_pos.z() >= table_.height) {
    out_.landed = true;
    out_.landing = ball_pos.head<2>();
    out_.on_opponent_half = ball_pos.x() > 0.0 && ball_pos.x() <= table_.half_length() + ball_radius_ &&
                            std::abs(ball_pos.y()) <= table_.half_width() + ball_radius_;
  }
}

StrokeOutcome StrokeJudge::Finish() const {
  StrokeOutcome o = out_;
  o.returned = o.hit && o.over_net && o.on_opponent_half;
  o.reward_time = CandidateHitTime();
  const Eigen::Vector3d u = !required_.isZero(0.0) ? required_ : ball_vel_after_hit_;
  const double u_norm = u.norm();
  const double inv_sigma2 = 1.0 / (config_.sigma_p * config_.sigma_p);
  double w_sum = 0.0, p_sum = 0.0, v_sum = 0.0;
  for (int i = 0; i < count_; ++i) {
    const Sample& s = ring_[(head_ + i) % kCapacity];
    const double dt = std::abs(s.t - o.reward_time);
    if (dt > config_.window) continue;
    const double w = std::exp(-config_.c_w * dt);  // eq. 14
    w_sum += w;
    ++o.window_samples;
    const Eigen::Vector3d d = s.b - s.r;
    if (!(s.rd.dot(d) > 0.0)) continue;  // racket not moving toward the ball
    ++o.gated_samples;
    p_sum += w * std::exp(-d.squaredNorm() * inv_sigma2);
    const double rd_norm = s.rd.norm();
    if (u_norm > 0.0) v_sum += w * s.rd.dot(u) / (rd_norm * u_norm);  // rd_norm > 0 by the gate
  }
  if (w_sum > 0.0) {
    o.reward_pos = p_sum / w_sum;
    o.reward_vel = v_sum / w_sum;
  }
  o.reward = config_.alpha * o.reward_pos + config_.beta * o.reward_vel;  // eq. 15
  return o;
}

}  // namespace ttbot::sim
