#pragma once
// The simulated human opponent (issue 4): sees the ball (truth plus noise), predicts where it
// will meet it, picks a target on the robot's virtual hitting plane from its profile, and
// swings its racket — ready, backswing, forward swing, contact, follow-through, back to ready —
// so that at contact the racket has the normal and velocity that send the ball to the target
// (opponent/stroke_aim.h). The ball then leaves the racket through the world's own contact
// physics (the racket is the world's opponent mocap body), so what the racket shows before
// contact is physically consistent with where the ball goes. See world/opponent_config.h for
// the profile's parameters and how the cues reveal the target progressively.
//
// Prediction from the opponent's side reuses the robot's FlightPredictor on the world turned
// by 180° about z (x, y → −x, −y; spin (ωx, ωy, ωz) → (−ωx, −ωy, ωz); a proper rotation, so
// the physics is the same): the opponent's "hitting plane" is x = contact_x.
//
// Use: Update() once per physics step before World::Step gives the racket pose for the end of
// the step; OnContact() when the world reports an opponent-racket contact; TakeStroke() returns
// each stroke once, at its contact or when its swing ended without one. Replanning runs at
// most every 20 ms until the forward swing starts (and once at a late change); each costs one
// prediction and a StrokeAim solve, warm started from the last one for the same target
// (~0.1 ms; ~0.5 ms cold). Allocation-free after construction.

#include <Eigen/Geometry>
#include <memory>

#include "common/random.h"
#include "sim/opponent/cartesian_quintic.h"
#include "sim/opponent/stroke_aim.h"
#include "sim/world/opponent_config.h"
#include "sim/world/world.h"

namespace ttbot::sim {

/// One stroke, as published on TT_OPPONENT_STROKE (the System adds the truth crossing).
struct OpponentStroke {
  int stroke_id = 0;
  int player_index = 0;
  double start_t = 0.0;    ///< backswing starts [s]
  double forward_t = 0.0;  ///< forward swing starts [s]
  double contact_t = 0.0;  ///< planned contact [s]
  bool late_change = false;
  double change_t = 0.0;
  Eigen::Vector2d first_target = Eigen::Vector2d::Zero();  ///< (y, z) on the robot's plane [m]
  Eigen::Vector2d target = Eigen::Vector2d::Zero();
  int target_region = 1;   ///< 0 forehand, 1 middle, 2 backhand (of the robot)
  bool hit = false;
};

class Opponent {
 public:
  enum class Phase { kReady, kBackswing, kForward, kFollow, kReturn };

  /// `robot_side`: the robot's prediction config (flight model, its hitting plane);
  /// `contact`: nominal contact coefficients. Throws std::invalid_argument on a bad config.
  Opponent(const sim::OpponentConfig& config, const prediction::PredictionConfig& robot_side,
           const planning::HittingStateConfig& contact, const models::TableConfig& table,
           const models::RacketGeometry& racket, uint64_t seed);
  ~Opponent();

  /// Back to the ready pose at rest, no stroke pending (a new rally).
  void Reset(double t);
  /// One physics step [t, t + dt]: sees the ball, plans, and gives the racket pose at t + dt.
  void Update(double t, double dt, const sim::BallTruth& ball, Eigen::Vector3d* center,
              Eigen::Quaterniond* orientation);
  /// The world reported that the ball touched the opponent's racket at time t.
  void OnContact(double t);
  /// The finished stroke (contact made, or swing over without one), once; false if none.
  bool TakeStroke(OpponentStroke* out);
  /// The rally is over: a stroke that has not met the ball is finished now, as a miss.
  void AbandonStroke();
  /// A stroke is under way and not yet reported (a contact now is this stroke's).
  bool live_stroke() const { return has_stroke_ && !reported_; }

  Phase phase() const { return phase_; }
  bool has_stroke() const { return has_stroke_; }
  const sim::PlayerProfile& profile() const { return profile_; }
  int player_index() const { return player_index_; }

 private:
  bool Plan(double t, const sim::BallTruth& ball);
  bool Aim(const Eigen::Vector2d& target, bool warm);
  void DrawTarget(Eigen::Vector2d* target, int* region);
  // Backswing from the racket's state at t to the backswing pose, at rest at the forward swing's start.
  void StartBackswing(double t);
  void StartSegment(double t, const Eigen::Vector3d& p1, const Eigen::Vector3d& v1, const Eigen::Vector3d& n1,
                    double duration);

  sim::OpponentConfig config_;
  sim::PlayerProfile profile_;
  int player_index_ = 0;
  prediction::PredictionConfig mirrored_;  // the opponent's side as the predictor sees it
  prediction::FlightPredictor predictor_;
  std::unique_ptr<prediction::FlightPrediction> prediction_;
  StrokeAim aim_;
  common::Rng rng_;
  double robot_plane_x_;

  Phase phase_ = Phase::kReady;
  Eigen::Vector3d ready_p_;
  Eigen::Vector3d ready_n_ = -Eigen::Vector3d::UnitX();
  // Current racket state (end of the last Update) and the segment it follows.
  Eigen::Vector3d p_, v_, a_, n_;
  CartesianQuintic segment_;
  double segment_t0_ = 0.0;
  Eigen::Vector3d n0_, n1_;  // normal from n0 to n1 over the segment (smoothstep slerp)
  double last_plan_t_ = -1e9;

  // The stroke being played.
  bool has_stroke_ = false;
  bool finished_ = false;
  bool reported_ = false;  // TakeStroke has returned the current stroke
  int stroke_counter_ = 0;
  OpponentStroke stroke_;
  Eigen::Vector3d contact_ball_p_, contact_ball_v_, contact_ball_w_;  // predicted ball at contact
  AimResult aim_result_;
  Eigen::Vector3d contact_center_, contact_velocity_, contact_normal_;
  Eigen::Vector3d velocity_noise_, normal_noise_;  // drawn once per stroke (unit normals)
  double bounce_x_ = 0.0;
  double bounce_base_ = 0.0;      // the drawn bounce point; bounce_x_ may differ while aiming
  bool aimed_ = false;            // an aim succeeded for this stroke
  int aim_attempts_ = 0;
  bool late_change_drawn_ = false;
  bool change_tried_ = false;
  double jitter_ = 0.0;           // contact-time error of this stroke [s]
  double change_fraction_ = 0.0;  // of the forward swing, when a late change happens
};

}  // namespace ttbot::sim
