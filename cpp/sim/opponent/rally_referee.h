#pragma once
// Rallies between the robot and the simulated opponent: starts each rally (the ball put in play
// in front of the opponent, who strikes it first), drives the opponent every physics step, and
// decides when and how a rally ends.
//
// Per physics step: BeforeStep() (maybe feed a new ball; the opponent's racket pose for the end
// of the step), World::Step(), AfterStep() (contacts; the opponent's finished stroke with the
// ball's true crossing of the robot's plane; the end of the rally). A rally ends when the ball
// reaches the floor or lies dead on the table (slower than 0.3 m/s, within 5 cm of the top), or
// after rally_timeout_s:
//   last hit by the opponent: its ball reached the robot's plane after one bounce → ROBOT_MISS,
//                             else OPPONENT_OUT;
//   last hit by the robot:    the robot's stroke was judged returned → OPPONENT_MISS, else ROBOT_MISS;
//   the opponent missed the feed → OPPONENT_MISS.
// `incoming_id()` counts new balls (a feed or an opponent contact): the robot's planner and judge
// treat each as a new ball (the planner decides only for balls coming towards the robot). Allocation-free per step.

#include <Eigen/Core>

#include "common/random.h"
#include "sim/opponent/opponent.h"
#include "sim/world/ball_model_config.h"

namespace ttbot::sim {

struct StrokeRecord {
  OpponentStroke stroke;
  int rally_id = 0;
  int flight_id = 0;
  double time = 0.0;  ///< when the record was made [s]
  bool has_true_hit = false;
  double true_hit_t = 0.0;
  Eigen::Vector3d true_hit = Eigen::Vector3d::Zero(), true_hit_vel = Eigen::Vector3d::Zero();
  Eigen::Vector3d ball_pos = Eigen::Vector3d::Zero(), ball_vel = Eigen::Vector3d::Zero();
  // The rest of the ball's truth at ball_t (the end of the contact's physics step), to fly it again.
  double ball_t = 0.0;
  Eigen::Vector3d ball_spin = Eigen::Vector3d::Zero();
  models::BallCoefficients coefficients;
};

struct RallyRecord {
  enum End : int8_t { kRobotMiss = 0, kOpponentMiss = 1, kOpponentOut = 2, kTimeout = 3 };
  int rally_id = 0;
  double start_t = 0.0, end_t = 0.0;
  int opponent_strokes = 0;
  int robot_returns = 0;
  End ended_by = kRobotMiss;
  int first_stroke_id = 0;
};

class RallyReferee {
 public:
  RallyReferee(const sim::WorldConfig& world, const prediction::PredictionConfig& robot_side,
               const planning::HittingStateConfig& contact, uint64_t seed);

  void BeforeStep(sim::World* w);
  /// `robot_returns`: the robot's returned strokes so far (the System's stroke judge).
  void AfterStep(const sim::World& w, int64_t robot_returns);

  bool TakeStroke(StrokeRecord* out);
  bool TakeRally(RallyRecord* out);

  int incoming_id() const { return incoming_id_; }
  const Opponent& opponent() const { return opponent_; }
  const sim::PlayerProfile& profile() const { return opponent_.profile(); }

 private:
  void EndRally(double t, RallyRecord::End how);

  sim::OpponentConfig config_;
  sim::BallModelConfig ball_;
  double robot_plane_x_;
  double table_height_;
  Opponent opponent_;
  common::Rng rng_;

  bool in_rally_ = false;
  double next_start_t_ = 0.5;
  int rally_counter_ = 0;
  RallyRecord rally_;
  bool rally_ready_ = false;  // a finished rally to take
  StrokeRecord stroke_;
  bool stroke_ready_ = false;
  int incoming_id_ = 0;
  enum class Hitter { kNone, kOpponent, kRobot } last_hitter_ = Hitter::kNone;
  bool last_opponent_true_hit_ = false;
  int64_t returns_at_robot_hit_ = 0;
  int64_t robot_returns_ = 0;
  int64_t returns_at_rally_start_ = 0;
  int64_t opponent_contacts_ = 0, robot_contacts_ = 0;
};

}  // namespace ttbot::sim
