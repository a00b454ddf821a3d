#pragma once
// The simulator's truth messages from its own types (the robot's messages: wire/robot_messages.h).
// Truth channels are for logging, judging and evaluation; nothing of the robot subscribes to them.

#include <ttbot_msgs/ball_truth_t.hpp>
#include <ttbot_msgs/opponent_stroke_t.hpp>
#include <ttbot_msgs/racket_pose_t.hpp>
#include <ttbot_msgs/rally_t.hpp>
#include <ttbot_msgs/stroke_result_t.hpp>

#include "sim/opponent/rally_referee.h"
#include "robot/own_stroke_reward.h"
#include "sim/world/stroke_judge.h"
#include "sim/world/world.h"

namespace ttbot::rt {

void FillBallTruth(double t, const sim::BallTruth& b, ttbot_msgs::ball_truth_t* m);
ttbot_msgs::racket_pose_t TrueRacketPose(const sim::RacketState& r, int8_t owner, double t);
void FillOpponentStroke(double t, const sim::StrokeRecord& r, ttbot_msgs::opponent_stroke_t* m);
void FillRally(double t, const sim::RallyRecord& r, int player_index, ttbot_msgs::rally_t* m);
/// The world judge's verdict `o` (its reward: the truth version) and the robot's own reward.
void FillStrokeResult(double t, const sim::StrokeOutcome& o, const robot::OwnStrokeRewardResult& own,
                      ttbot_msgs::stroke_result_t* m);

}  // namespace ttbot::rt
