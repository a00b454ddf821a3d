#pragma once
// Judge of one robot stroke, from the truth stream (issue 3, item 8; published on
// TT_STROKE_RESULT as ttbot_msgs::stroke_result_t): hit or not, over the net, landing point,
// landed on the opponent's half, closest ball–racket distance, and the striking-point paper's
// reward of the stroke on the truth.
//
// Use: Reset() when the stroke starts (e.g. with the hitting movement); SetStrikeTime(t_h) with
// each plan's predicted striking time; then every control tick
// (500 Hz) AddSample(t, ball pos/vel, racket centre pos/vel), and OnContact(t, kind, pos) for
// every ball contact the world reports (time of the impact, not of the tick); Finish() once the
// flight is over. World frame, SI units, times [s] on one clock.
//
// Classification (all after the hit, i.e. after the first Contact::kRobotRacket):
//   over_net  the ball centre crosses the plane x = 0 towards +x (linear interpolation between
//             consecutive samples) at a height z_c > table height, and either z_c > net top or
//             |y_c| > net half-width (around the post, which the rules allow). A ball that
//             touched the net and still crossed is over the net (in a rally it is in play);
//             `net_touched` says it touched. Only the first crossing counts.
//   landing   the first Contact::kTable after the hit, on the top surface (centre at or above
//             the surface height: a side-face hit is no landing) → `landed`, `landing` = (x, y).
//   on_opponent_half  landed with 0 < x ≤ length/2 + r and |y| ≤ width/2 + r (r = ball radius:
//             an edge ball's centre may be up to r beyond the line).
//   returned  hit ∧ over_net ∧ on_opponent_half.
//   min_distance  min over all samples since Reset of ‖b(t) − r(t)‖ (centres) [m].
//
// Reward: the striking-point paper's eqs. 10–15 (prediction/striking_reward.h) on the truth
// samples, centred on the plan's predicted striking time t_h (SetStrikeTime: the paper's t_h);
// without a plan, on the time of min_distance. This is the truth version, kept for comparison:
// the reward the robot learns from is the same equations on its own data
// (robot/own_stroke_reward.h), which TT_STROKE_RESULT carries beside this one.

#include <Eigen/Core>
#include <limits>

#include "prediction/striking_reward.h"
#include "models/table.h"
#include "sim/shared_models.h"
#include "sim/world/world.h"  // Contact

namespace ttbot::sim {

struct StrokeOutcome {
  bool hit = false;
  double hit_time = 0.0;          ///< first robot-racket contact [s] (valid if hit)
  bool over_net = false;
  bool net_touched = false;       ///< touched the net after the hit
  bool landed = false;            ///< touched the table top after the hit
  Eigen::Vector2d landing = Eigen::Vector2d::Zero();  ///< (x, y) of the first table contact [m]
  bool on_opponent_half = false;
  bool returned = false;          ///< hit ∧ over_net ∧ on_opponent_half
  double min_distance = std::numeric_limits<double>::infinity();  ///< [m]
  double min_distance_time = 0.0; ///< [s]
  double reward_time = 0.0;       ///< t_h used by the reward [s]
  double reward = 0.0;            ///< R (eq. 15), on the truth
  double reward_pos = 0.0;        ///< R_p
  double reward_vel = 0.0;        ///< R_v
  int reward_samples = 0;         ///< samples in the sums (racket moving towards the incoming ball)
};

class StrokeJudge {
 public:
  /// `ball_radius` [m] for the landing tolerance.
  StrokeJudge(const TableConfig& table, const prediction::StrikingRewardConfig& config, double ball_radius = 0.020);

  void Reset();
  /// The predicted striking time t_h of the stroke's plan [s] (the last call counts).
  void SetStrikeTime(double t_h) { strike_t_ = t_h, have_strike_t_ = true; }
  /// One tick: ball centre position [m] and velocity [m/s], racket centre position and velocity.
  void AddSample(double t, const Eigen::Vector3d& ball_pos, const Eigen::Vector3d& ball_vel,
                 const Eigen::Vector3d& racket_pos, const Eigen::Vector3d& racket_vel);
  /// A ball contact of kind `kind` at time t [s], ball centre at `ball_pos` [m].
  void OnContact(double t, Contact kind, const Eigen::Vector3d& ball_pos);
  /// The outcome so far (the reward over the stored samples); may be called at any time.
  StrokeOutcome Finish() const;

  /// So far: the ball has touched the robot's racket; the reward's t_h (the plan's striking
  /// time, else the time of the closest sample). Cheap, unlike Finish().
  bool hit() const { return out_.hit; }
  double reward_time() const { return have_strike_t_ ? strike_t_ : out_.min_distance_time; }

  /// Counted samples the reward's ring overwrote (0 for any stroke of ~2 s or less).
  int64_t dropped_samples() const { return reward_.overwritten(); }
  const prediction::StrikingRewardConfig& config() const { return reward_.config(); }

 private:
  TableConfig table_;
  double ball_radius_;
  StrokeOutcome out_;
  prediction::StrikingReward reward_;
  bool have_strike_t_ = false;
  double strike_t_ = 0.0;
  bool have_prev_ = false;
  Eigen::Vector3d prev_ball_ = Eigen::Vector3d::Zero();
  bool crossed_ = false;
};

}  // namespace ttbot::sim
