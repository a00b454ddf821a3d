#pragma once
// The robot's flight id: one number per ball that comes towards the robot, carried by every
// robot-side message about it (TT_BALL_STATE, TT_DECISION, TT_STRIKE_PLAN, TT_STROKE_RESULT), so
// that a learning job joins decision, plan and outcome on it. It is the robot's own count, from
// what it perceives; the simulator's truth keeps its own (ball_truth_t.flight_id).
//
// An incoming ball opens
//   - when perception sees the opponent's swing start (perception/swing_detector.h) while no
//     incoming ball is open, or
//   - at the first ball state of a perceived track coming towards the robot (vx < −min_speed)
//     while none is open (a launcher's serve has no swing);
// the first incoming track after a swing is bound to the ball the swing opened, and a track
// restarted within max_gap_s (perception lost and found the same ball) stays with it.
// A track that cannot rise to the playing surface (ballistic apex z + max(v_z, 0)² / 2g below
// min_apex_z, the table top plus the ball's radius) opens and binds nothing: it is a ball on the
// floor, e.g. the robot's return come back off the floor behind the opponent's end (seen in a
// striking run: x 2.6 m, z 3 cm, v_x −2.6 m/s, where preparing for it kept the arm from the next
// serve). A low ball struck upwards still qualifies.
// It closes when a track leaves towards the opponent (the robot's return, a rally's feed), when
// the ball is past the robot (x below past_x; such a ball never opens one), or when it has not
// been seen for max_gap_s.
// The decision window of the preparation policy is the time an incoming ball is open.

#include <Eigen/Core>
#include <algorithm>
#include <limits>

#include "perception/swing_detector.h"

namespace ttbot::robot {

class IncomingBall {
 public:
  /// `past_x`: a ball below this x is behind the robot; `min_speed`: a track opens or binds an
  /// incoming ball only when it comes at least this fast (a slow one is clutter the filter
  /// followed; balls in play come at 3–20 m/s); `max_gap_s`: longer unseen, the ball is gone.
  /// `min_apex_z`, `gravity`: a track must be able to rise this high [m] under gravity [m/s²].
  static constexpr double kMinSpeed = 1.5;  ///< [m/s] the default min_speed
  static constexpr double kMaxGapS = 0.5;   ///< [s] the default max_gap_s
  IncomingBall(const perception::SwingDetectorConfig& swing, double past_x, double min_speed = kMinSpeed,
               double max_gap_s = kMaxGapS, double min_apex_z = -std::numeric_limits<double>::infinity(),
               double gravity = 9.81)
      : swing_(swing), past_x_(past_x), min_speed_(min_speed), max_gap_s_(max_gap_s), min_apex_z_(min_apex_z),
        gravity_(gravity) {}

  /// A ball state of perceived track `track` at t.
  void OnBallState(double t, int track, const Eigen::Vector3d& pos, const Eigen::Vector3d& vel) {
    if (open_ && bound_ && t - last_seen_t_ > max_gap_s_) open_ = false;
    if (vel.x() < 0.0) {
      // A ball behind the robot is not coming to it: an open ball is over, and none opens.
      if (pos.x() < past_x_) {
        if (open_ && bound_) open_ = false;
        return;
      }
      const bool same = open_ && bound_ && track == track_;
      if (!same && vel.x() > -min_speed_) return;  // too slow to be a ball in play
      if (!same && pos.z() + 0.5 * std::max(vel.z(), 0.0) * std::max(vel.z(), 0.0) / gravity_ < min_apex_z_)
        return;  // a ball on the floor
      if (!open_) Open(t, /*by_swing=*/false);
      if (!bound_) flight_start_t_ = t;
      bound_ = true;
      track_ = track;
      last_seen_t_ = t;
    } else if (open_ && bound_ && track != track_) {
      open_ = false;  // a track leaving towards the opponent: the incoming ball is over
    }
  }

  /// A racket frame at t: the perceived racket speed (have = false: no estimate).
  void OnRacketFrame(double t, bool have, double speed) {
    if (open_ && bound_ && t - last_seen_t_ > max_gap_s_) open_ = false;
    if (!have || !swing_.Update(t, speed)) return;
    if (!open_) Open(t, /*by_swing=*/true);
    else if (!bound_) swing_t_ = t;  // a later swing before the ball: that one hits it
  }

  int flight_id() const { return flight_id_; }
  /// The decision window: an incoming ball is open.
  bool open() const { return open_; }
  bool has_swing() const { return has_swing_; }
  double swing_t() const { return swing_t_; }
  /// The detector's latest swing start, whatever the window made of it (the target predictor's
  /// phase input: python/ttbot/anticipation/samples.py finds the same one in a racket series).
  bool swing_seen() const { return swing_.has_start(); }
  double latest_swing_t() const { return swing_.start_t(); }
  /// When its track was first perceived coming towards the robot; +∞ before.
  double flight_start_t() const { return bound_ ? flight_start_t_ : std::numeric_limits<double>::infinity(); }

 private:
  void Open(double t, bool by_swing) {
    ++flight_id_;
    open_ = true;
    bound_ = false;
    has_swing_ = by_swing;
    swing_t_ = t;
    last_seen_t_ = t;
  }

  perception::SwingDetector swing_;
  double past_x_, min_speed_, max_gap_s_, min_apex_z_, gravity_;
  int flight_id_ = 0;
  bool open_ = false, bound_ = false, has_swing_ = false;
  int track_ = -1;
  double swing_t_ = 0.0, flight_start_t_ = 0.0, last_seen_t_ = 0.0;
};

}  // namespace ttbot::robot
