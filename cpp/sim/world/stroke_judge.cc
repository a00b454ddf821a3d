#include "sim/world/stroke_judge.h"

#include <cmath>

namespace ttbot::sim {

StrokeJudge::StrokeJudge(const TableConfig& table, const prediction::StrikingRewardConfig& config,
                         double ball_radius)
    : table_(table), ball_radius_(ball_radius), reward_(config) {
  Reset();
}

void StrokeJudge::Reset() {
  out_ = StrokeOutcome{};
  reward_.Reset();
  have_strike_t_ = false;
  have_prev_ = false;
  crossed_ = false;
}

void StrokeJudge::AddSample(double t, const Eigen::Vector3d& ball_pos, const Eigen::Vector3d& ball_vel,
                            const Eigen::Vector3d& racket_pos, const Eigen::Vector3d& racket_vel) {
  const double d = (ball_pos - racket_pos).norm();
  if (d < out_.min_distance) out_.min_distance = d, out_.min_distance_time = t;

  if (out_.hit && t >= out_.hit_time) {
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

  reward_.AddSample(t, ball_pos, ball_vel, racket_pos, racket_vel);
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
  const prediction::StrikingRewardValue r = reward_.Evaluate(reward_time());
  o.reward_time = r.t_h;
  o.reward = r.reward;
  o.reward_pos = r.reward_pos;
  o.reward_vel = r.reward_vel;
  o.reward_samples = r.samples;
  return o;
}

}  // namespace ttbot::sim
