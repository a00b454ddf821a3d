#include "rt/sim_messages.h"

#include "wire/robot_messages.h"

namespace ttbot::rt {

using wire::CopyVec3;
using wire::ToUtime;

void FillBallTruth(double t, const sim::BallTruth& b, ttbot_msgs::ball_truth_t* m) {
  *m = ttbot_msgs::ball_truth_t{};
  m->utime = ToUtime(t);
  CopyVec3(b.state.pos, m->pos);
  CopyVec3(b.state.vel, m->vel);
  CopyVec3(b.state.spin, m->spin);
  m->flight_id = b.flight_id;
  m->in_play = b.in_play;
  m->last_contact = static_cast<int8_t>(b.last_contact);
  m->k_drag = b.coefficients.k_drag;
  m->k_magnus = b.coefficients.k_magnus;
}

ttbot_msgs::racket_pose_t TrueRacketPose(const sim::RacketState& r, int8_t owner, double t) {
  ttbot_msgs::racket_pose_t m{};
  m.utime = ToUtime(t);
  m.owner = owner;
  m.source = ttbot_msgs::racket_pose_t::SOURCE_TRUTH;
  CopyVec3(r.center, m.center);
  CopyVec3(r.normal, m.normal);
  CopyVec3(r.velocity, m.velocity);
  m.confidence = 1.0;
  m.model_version = -1;  // no CRF involved
  return m;
}

void FillOpponentStroke(double t, const sim::StrokeRecord& r, ttbot_msgs::opponent_stroke_t* m) {
  const sim::OpponentStroke& s = r.stroke;
  m->utime = ToUtime(t);
  m->stroke_id = s.stroke_id;
  m->rally_id = r.rally_id;
  m->flight_id = r.flight_id;
  m->player_index = static_cast<int8_t>(s.player_index);
  m->start_utime = ToUtime(s.start_t);
  m->forward_utime = ToUtime(s.forward_t);
  m->contact_utime = ToUtime(s.contact_t);
  m->late_change = s.late_change;
  m->change_utime = s.late_change ? ToUtime(s.change_t) : 0;
  for (int i = 0; i < 2; ++i) {
    m->first_target[i] = s.first_target[i];
    m->target[i] = s.target[i];
  }
  m->target_region = static_cast<int8_t>(s.target_region);
  m->hit = s.hit;
  m->has_true_hit = s.hit && r.has_true_hit;
  CopyVec3(r.true_hit, m->true_hit);
  CopyVec3(r.true_hit_vel, m->true_hit_vel);
  m->true_hit_utime = m->has_true_hit ? ToUtime(r.true_hit_t) : 0;
  CopyVec3(r.ball_pos, m->ball_pos);
  CopyVec3(r.ball_vel, m->ball_vel);
  m->ball_utime = ToUtime(r.ball_t);
  CopyVec3(r.ball_spin, m->ball_spin);
  models::BallCoefficientsToArray(r.coefficients, m->ball_coefficients);
}

void FillRally(double t, const sim::RallyRecord& r, int player_index, ttbot_msgs::rally_t* m) {
  m->utime = ToUtime(t);
  m->rally_id = r.rally_id;
  m->player_index = static_cast<int8_t>(player_index);
  m->start_utime = ToUtime(r.start_t);
  m->opponent_strokes = r.opponent_strokes;
  m->robot_returns = r.robot_returns;
  m->ended_by = static_cast<int8_t>(r.ended_by);
  m->first_stroke_id = r.first_stroke_id;
}

void FillStrokeResult(double t, const sim::StrokeOutcome& o, const robot::OwnStrokeRewardResult& own,
                      ttbot_msgs::stroke_result_t* m) {
  m->reward_valid = own.valid;
  m->reward = own.value.reward;
  m->reward_pos = own.value.reward_pos;
  m->reward_vel = own.value.reward_vel;
  m->reward_samples = own.value.samples;
  m->reward_utime = own.valid ? ToUtime(own.value.t_h) : 0;
  m->utime = ToUtime(t);
  m->hit = o.hit;
  m->over_net = o.over_net;
  m->landed = o.landed;
  m->on_opponent_half = o.on_opponent_half;
  m->landing[0] = o.landing.x();
  m->landing[1] = o.landing.y();
  m->min_distance = o.min_distance;
  m->truth_reward = o.reward;
  m->truth_reward_pos = o.reward_pos;
  m->truth_reward_vel = o.reward_vel;
  m->truth_reward_samples = o.reward_samples;
  m->hit_utime = o.hit ? ToUtime(o.hit_time) : 0;
}

}  // namespace ttbot::rt
