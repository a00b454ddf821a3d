#pragma once
// The striking-point paper's reward (eqs. 10–15, prediction/striking_reward.h) from the robot's own
// data, as a real robot computes it (issue 12): the racket centre where forward kinematics of the
// measured joints puts it, its velocity J_v(q) q̇, and the ball as perception last estimated it
// for the incoming ball, carried to the control tick by gravity alone (at most max_ball_age_s:
// ≤ 1 camera period normally; drag changes the speed by < 0.1 % in that time). t_h is the
// predicted striking time of the last plan made for that ball, whether or not the sequencer could
// take it: a striking point the arm cannot reach in time (or at all) earns what the racket did
// around it, typically little, and the database learns not to choose it (the paper stores every
// trial's reward).
//
// The sums run while the ball is incoming. Perception's filter follows the incoming ball for a
// few frames past the contact (it needs them to see the bounce off the racket), so when the robot
// sees its ball leave towards the opponent (the incoming ball closes with v_x > 0), it ends the
// incoming ball at its own estimate of the contact: the counted sample where its racket came
// closest to the ball (largest f_p) before that. Without such a sighting (a miss) nothing is cut.
//
// A stroke opens with the first plan of a robot flight id and stays open until a plan for
// another flight comes; Result(flight_id) gives the reward of the open one or of the one before.
// The striking database learns from this reward; the simulator's judge computes the same
// equations on the truth for comparison (sim/world/stroke_judge.h). Allocation-free.

#include <Eigen/Core>
#include <limits>

#include "kinematics/wam_dh.h"
#include "prediction/striking_reward.h"

namespace ttbot::robot {

struct OwnStrokeRewardResult {
  bool valid = false;  ///< a plan was made for that flight
  int flight_id = 0;
  prediction::StrikingRewardValue value;
};

class OwnStrokeReward {
 public:
  OwnStrokeReward(const prediction::StrikingRewardConfig& config, double gravity, double max_ball_age_s = 0.02)
      : reward_(config), gravity_(gravity), max_age_(max_ball_age_s) {}

  /// A plan for robot flight `flight_id` (taken or refused), predicted striking time t_h.
  void OnPlan(int flight_id, double t_h);
  /// Perception's estimate of the incoming ball `flight_id` (0: no incoming ball) at time t.
  void OnBall(double t, int flight_id, const Eigen::Vector3d& pos, const Eigen::Vector3d& vel);
  /// A control tick at t: the measured arm (frames by forward kinematics of q) and q̇.
  void OnControl(double t, const kinematics::WamFrames& frames, const kinematics::JointVector& qd);

  bool open() const { return open_flight_ != 0; }
  /// The open stroke's ball was seen leaving towards the opponent (at that time; else +inf).
  double left_time() const { return left_t_; }
  OwnStrokeRewardResult Result(int flight_id) const;

 private:
  prediction::StrikingReward reward_;
  double gravity_, max_age_;
  int open_flight_ = 0;
  double t_h_ = 0.0;
  OwnStrokeRewardResult last_;  // the stroke before the open one
  int ball_flight_ = 0;  // of the last estimate
  double left_t_ = std::numeric_limits<double>::infinity();  // the ball was seen leaving (hit)
  double ball_t_ = 0.0;
  Eigen::Vector3d ball_pos_ = Eigen::Vector3d::Zero(), ball_vel_ = Eigen::Vector3d::Zero();
};

}  // namespace ttbot::robot
