#pragma once
// The robot's messages from its own types: one function per LCM type the robot publishes, so that
// the loop holds no field-by-field copying. Each fills a message the caller owns (sized once, so
// that a tick never allocates) and takes times in seconds of the robot's clock; utime is µs.
// The simulator's truth messages are filled in rt/sim_messages.h.

#include <cstdint>

#include <ttbot_msgs/ball_detections_t.hpp>
#include <ttbot_msgs/ball_position_t.hpp>
#include <ttbot_msgs/ball_state_t.hpp>
#include <ttbot_msgs/racket_pose_t.hpp>
#include <ttbot_msgs/robot_command_t.hpp>
#include <ttbot_msgs/robot_state_t.hpp>
#include <ttbot_msgs/strike_plan_t.hpp>
#include <ttbot_msgs/target_prediction_t.hpp>

#include "perception/ball_detection.h"
#include "perception/ball_pipeline.h"
#include "perception/racket_pose_estimator.h"
#include "planning/strike_planner.h"
#include "prediction/target_predictor.h"

namespace ttbot::wire {

/// Seconds of a clock to the wire's microseconds.
inline int64_t ToUtime(double t) { return static_cast<int64_t>(std::llround(t * 1e6)); }

template <class V>
void CopyVec3(const V& v, double out[3]) {
  for (int i = 0; i < 3; ++i) out[i] = v[i];
}

/// Camera `camera`'s candidates of one frame set; `m`'s arrays must have capacity for them.
void FillBallDetections(double t, int camera, int64_t frame_seq, const perception::CameraCandidates& c,
                        ttbot_msgs::ball_detections_t* m);
/// A triangulated point with an isotropic covariance sigma² I.
void FillBallPosition(double t, const Eigen::Vector3d& p, int camera_mask, double rms_px, double sigma,
                      ttbot_msgs::ball_position_t* m);
/// The filter's state (position, velocity, spin; the covariance of position and velocity).
void FillBallState(double t, const perception::BallEstimate& s, int8_t source, int32_t flight_id,
                   ttbot_msgs::ball_state_t* m);
/// A plan of the striking pipeline.
void FillStrikePlan(double t, const planning::StrikePlan& plan, ttbot_msgs::strike_plan_t* m);
/// The target prediction at the racket frame exposed at `utime` [us], from the racket pose and
/// ball state of those utimes (-1: none) and the n raw inputs (n = 0 when there was none);
/// m->inputs must have capacity for n.
void FillTargetPrediction(int64_t utime, int32_t flight_id, int64_t racket_utime, int64_t ball_utime,
                          double time_since_swing, const prediction::TargetPrediction& p, const double* inputs, int n,
                          ttbot_msgs::target_prediction_t* m);
/// The opponent's racket as perception estimated it.
void FillRacketPose(const perception::RacketPoseEstimate& e, ttbot_msgs::racket_pose_t* m);

}  // namespace ttbot::wire
