#include "sim/opponent/rally_referee.h"

namespace ttbot::sim {

RallyReferee::RallyReferee(const sim::WorldConfig& world, const prediction::PredictionConfig& robot_side,
                           const planning::HittingStateConfig& contact, uint64_t seed)
    : config_(world.opponent),
      ball_(world.ball),
      robot_plane_x_(robot_side.hitting_plane_x),
      table_height_(world.table.height),
      opponent_(world.opponent, robot_side, contact, world.table, world.racket, seed),
      rng_(seed ^ 0x4a11ull) {}

void RallyReferee::BeforeStep(sim::World* w) {
  const double t = w->time();
  if (!in_rally_ && t >= next_start_t_) {
    // A new rally: the ball is put in play in front of the opponent.
    in_rally_ = true;
    rally_ = RallyRecord{};
    rally_.rally_id = ++rally_counter_;
    rally_.start_t = t;
    last_hitter_ = Hitter::kNone;
    last_opponent_true_hit_ = false;
    returns_at_rally_start_ = robot_returns_;
    opponent_.Reset(t);
    models::BallState feed;
    feed.pos = Eigen::Vector3d(config_.feed_position.data());
    feed.pos.y() += rng_.Uniform(-config_.feed_y_spread, config_.feed_y_spread);
    feed.vel = Eigen::Vector3d(config_.feed_velocity.data());
    w->SetBall(feed, ball_.Draw(&rng_));
    ++incoming_id_;  // a new ball: the robot's judge closes the last one, its planner starts afresh
    opponent_contacts_ = w->contacts(sim::Contact::kOpponentRacket);
    robot_contacts_ = w->contacts(sim::Contact::kRobotRacket);
  }
  Eigen::Vector3d c;
  Eigen::Quaterniond q;
  opponent_.Update(t, w->dt(), w->ball(), &c, &q);
  w->SetOpponentRacketTarget(c, q);
}

void RallyReferee::EndRally(double t, RallyRecord::End how) {
  in_rally_ = false;
  rally_.end_t = t;
  rally_.ended_by = how;
  rally_.robot_returns = static_cast<int>(robot_returns_ - returns_at_rally_start_);
  rally_ready_ = true;
  next_start_t_ = t + config_.rally_pause_s;
}

void RallyReferee::AfterStep(const sim::World& w, int64_t robot_returns) {
  const double t = w.time();
  robot_returns_ = robot_returns;
  if (w.contacts(sim::Contact::kOpponentRacket) > opponent_contacts_) {
    opponent_contacts_ = w.contacts(sim::Contact::kOpponentRacket);
    if (last_hitter_ != Hitter::kOpponent) {
      // A contact is a stroke only if the opponent was swinging at this ball (not a passive touch).
      const bool stroke = opponent_.live_stroke();
      opponent_.OnContact(t);
      last_hitter_ = Hitter::kOpponent;
      ++incoming_id_;
      rally_.opponent_strokes += stroke;
      // Where this ball would cross the robot's plane (truth, no robot racket).
      stroke_ = StrokeRecord{};
      stroke_.rally_id = rally_.rally_id;
      stroke_.flight_id = w.flight_id();
      stroke_.ball_pos = w.ball().state.pos;
      stroke_.ball_vel = w.ball().state.vel;
      stroke_.ball_t = t;
      stroke_.ball_spin = w.ball().state.spin;
      stroke_.coefficients = w.ball().coefficients;
      int bounces = 0;
      stroke_.has_true_hit = w.TruthPlaneCrossing(robot_plane_x_, 2.0, &stroke_.true_hit_t, &stroke_.true_hit,
                                                  &stroke_.true_hit_vel, &bounces) &&
                             bounces == 1;  // a legal ball for the robot: one bounce on its half
      last_opponent_true_hit_ = stroke_.has_true_hit;
    }
  }
  if (w.contacts(sim::Contact::kRobotRacket) > robot_contacts_) {
    robot_contacts_ = w.contacts(sim::Contact::kRobotRacket);
    if (last_hitter_ != Hitter::kRobot) {
      last_hitter_ = Hitter::kRobot;
      returns_at_robot_hit_ = robot_returns;
    }
  }
  // The end of the rally first: a swing still waiting for its ball is then a miss of this rally
  // (published before the rally's record).
  if (in_rally_) {
    const models::BallState& b = w.ball().state;
    const bool dead = b.vel.norm() < 0.3 && b.pos.z() < table_height_ + 0.05;
    const bool over = !w.ball().in_play || dead;
    if (over || t - rally_.start_t > config_.rally_timeout_s) {
      RallyRecord::End how = RallyRecord::kTimeout;
      if (over) {
        switch (last_hitter_) {
          case Hitter::kNone: how = RallyRecord::kOpponentMiss; break;
          case Hitter::kOpponent: how = last_opponent_true_hit_ ? RallyRecord::kRobotMiss : RallyRecord::kOpponentOut; break;
          case Hitter::kRobot:
            how = robot_returns > returns_at_robot_hit_ ? RallyRecord::kOpponentMiss : RallyRecord::kRobotMiss;
            break;
        }
      }
      opponent_.AbandonStroke();
      EndRally(t, how);
    }
  }
  OpponentStroke s;
  if (opponent_.TakeStroke(&s)) {
    if (!s.hit) {  // a swing without contact
      stroke_ = StrokeRecord{};
      stroke_.rally_id = rally_.rally_id;
      stroke_.flight_id = w.flight_id();
    }
    stroke_.stroke = s;
    stroke_.time = t;
    stroke_ready_ = true;
    if (rally_.first_stroke_id == 0) rally_.first_stroke_id = s.stroke_id;
  }
}

bool RallyReferee::TakeStroke(StrokeRecord* out) {
  if (!stroke_ready_) return false;
  stroke_ready_ = false;
  *out = stroke_;
  return true;
}

bool RallyReferee::TakeRally(RallyRecord* out) {
  if (!rally_ready_) return false;
  rally_ready_ = false;
  *out = rally_;
  return true;
}

}  // namespace ttbot::sim
