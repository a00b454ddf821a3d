#include "robot/own_stroke_reward.h"

#include <cmath>

namespace ttbot::robot {

void OwnStrokeReward::OnPlan(int flight_id, double t_h) {
  if (flight_id == 0) return;
  if (flight_id != open_flight_) {
    if (open_flight_ != 0) last_ = Result(open_flight_);
    reward_.Reset();
    open_flight_ = flight_id;
    left_t_ = std::numeric_limits<double>::infinity();
  }
  t_h_ = t_h;
}

void OwnStrokeReward::OnBall(double t, int flight_id, const Eigen::Vector3d& pos, const Eigen::Vector3d& vel) {
  if (open_flight_ != 0 && ball_flight_ == open_flight_ && flight_id != open_flight_ && vel.x() > 0.0 &&
      !(left_t_ < t))
    left_t_ = t;  // the ball it followed now goes back towards the opponent
  ball_flight_ = flight_id;  // 0: the incoming ball is over (returned, past, lost); it stops counting
  ball_t_ = t;
  ball_pos_ = pos;
  ball_vel_ = vel;
}

void OwnStrokeReward::OnControl(double t, const kinematics::WamFrames& frames, const kinematics::JointVector& qd) {
  if (open_flight_ == 0 || ball_flight_ != open_flight_) return;
  const double age = t - ball_t_;
  if (age < -1e-9 || age > max_age_) return;
  const Eigen::Vector3d g(0.0, 0.0, -gravity_);
  const Eigen::Vector3d ball_pos = ball_pos_ + age * ball_vel_ + 0.5 * age * age * g;
  const Eigen::Vector3d ball_vel = ball_vel_ + age * g;
  const Eigen::Vector3d racket_vel = (kinematics::WamToolJacobian(frames).topRows<3>() * qd).eval();
  reward_.AddSample(t, ball_pos, ball_vel, frames.tool.translation(), racket_vel);
}

OwnStrokeRewardResult OwnStrokeReward::Result(int flight_id) const {
  if (flight_id != 0 && flight_id == open_flight_) {
    OwnStrokeRewardResult r;
    r.valid = true;
    r.flight_id = flight_id;
    const double contact = reward_.ClosestTime(left_t_);
    r.value = reward_.Evaluate(t_h_, std::isfinite(left_t_) && !std::isnan(contact) ? contact : left_t_);
    return r;
  }
  if (flight_id != 0 && flight_id == last_.flight_id) return last_;
  return OwnStrokeRewardResult{};
}

}  // namespace ttbot::robot
