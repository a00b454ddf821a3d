#pragma once
// One outcome episode of the anticipation paper's experiments (Wang et al. 2011, Sec. IV: "for
// each recorded rally in the training set, we simulate the outcome of every combination of the
// preparation pose and reaction time"; ALGORITHMS.md part A, Experiments).
//
// The run starts with the arm at rest in the awaiting pose and no ball. At ball_t the world puts
// the recorded ball in play: its state just after the opponent's contact (position, velocity,
// spin) with its flight's drawn coefficients (opponent_stroke_t, the data sets' stroke rows). The
// robot is made to start its move to `pose` at the first control tick at or after move_t
// (planning::StrikePlanner::SchedulePreparation); the rest runs as in play: perception of the
// ball, prediction, striking, the stroke judge. The run ends when the judge has decided the
// stroke (the replay check, robot_racket_solid false: when the ball crosses the hitting plane), or
// at executive.duration_s.
//
// The caller places ball_t so that the tasks' phases relative to the contact are those of the
// recording (a shift by a multiple of every period, python/ttbot/anticipation/outcomes.py), and
// move_t = ball_t + tau for the reaction time tau relative to the contact.
//
// Simulator truth is used here only to start the ball and to judge the stroke (and, for the
// replay check, to record where the ball crosses the hitting plane); the robot sees none of it.

#include <Eigen/Core>

#include "decision/preparation_pose.h"
#include "models/ball_model.h"
#include "sim/world/stroke_judge.h"

namespace ttbot::rt {

struct OutcomeEpisode {
  double ball_t = 0.5;  ///< when the ball is put in play [s of the run]
  models::BallState ball;
  models::BallCoefficients coefficients;
  bool move = true;  ///< false: the robot is not made to move (with strike.enabled false: out of the way)
  decision::PreparationPose pose = decision::PreparationPose::kMiddle;
  double move_t = 0.5;  ///< [s of the run]
  /// false: the ball flies through the robot's racket (with strike.enabled false, the robot is
  /// out of the way: the replay check).
  bool robot_racket_solid = true;
  /// true: once nothing the robot does can change the verdict (after a hit, past the reward
  /// window and flying away; after a miss, well past the hitting plane and the reward window),
  /// the ball flies on alone to the verdict, with no arm, control or perception (System::
  /// EpisodeFlyAlone; the same verdict, tested, at ~40 % less cost). max_torque_ratio then covers
  /// the run up to that moment.
  bool fly_alone = true;
};

struct OutcomeEpisodeResult {
  bool judged = false;       ///< the stroke judge decided (else the run hit its duration)
  sim::StrokeOutcome outcome;  ///< the judge's verdict (valid when judged)
  bool refused = false;      ///< the planner refused an unsafe plan for this ball
  double end_t = 0.0;         ///< when the run ended [s]
  double max_torque_ratio = 0.0;
  /// The ball's first crossing of the hitting plane towards the robot (truth, interpolated
  /// between physics steps): the replay check against the recorded true_hit.
  bool crossed = false;
  double cross_t = 0.0;
  Eigen::Vector3d cross_pos = Eigen::Vector3d::Zero();
};

}  // namespace ttbot::rt
