#pragma once
// Judge of one robot stroke, from the truth stream (issue 3, item 8; published on
// TT_STROKE_RESULT as ttbot_msgs::stroke_result_t): hit or not, over the net, landing point,
// landed on the opponent's half, closest ball–racket distance, and the striking-point paper's
// reward of the stroke.
//
// Use: Reset() when the stroke starts (e.g. with the hitting movement); optionally
// SetRequiredBallVelocity(v) with the plan's outgoing ball velocity; then every control tick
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
// Reward (after Huang et al. 2015, eq. 10–15; the paper's exact eq. 10–13 are not at hand, so
// the forms below are this code's, built from their description: "how well the racket's path
// coincided with the ball's around the hit", a position and a velocity-angle term, exponential
// time weights, counted only while the racket moves toward the ball):
//   t_h = the hit time (first robot-racket contact); without a hit, the time of min_distance.
//   K = samples k with |t_k − t_h| ≤ window;   w_k = exp(−c_w |t_k − t_h|)            (eq. 14)
//   g_k = 1 if ṙ_k · (b_k − r_k) > 0 (the racket moves toward the ball), else 0
//   R_p = Σ_K g_k w_k exp(−‖r_k − b_k‖² / σ_p²) / Σ_K w_k                      (eq. 10, 12)
//   R_v = Σ_K g_k w_k cos∠(ṙ_k, u) / Σ_K w_k                                   (eq. 11, 13)
//   R   = α R_p + β R_v                                                           (eq. 15)
// where u is the ball's required outgoing velocity (SetRequiredBallVelocity, from the racket
// hitting state of the plan) or, if none was given, the ball's actual velocity at the first
// sample after the hit; with neither (no plan, no hit) the cos terms are 0.
// Why these forms: the Gaussian of the distance is 1 when the centres coincide and fades on
// the scale σ_p (a blade radius), so R_p ∈ [0, 1] rewards being at the ball around t_h, not
// only at one instant; the cosine is the smooth, bounded measure of the angle, R_v ∈ [−1, 1],
// and it compares the swing with where the ball must go — the ball's own velocity flips sign
// at the hit, so comparing with it would cancel before against after. The normaliser is the
// weight of the whole window, gated samples included, so a racket that moves toward the ball
// only briefly (or stands still: ṙ = 0) scores less and the scale is the same for every stroke
// (the striking database averages rewards of different strokes). R_p, R_v = 0 with no sample
// in the window.
//
// Storage: a ring of kCapacity samples (no allocation per sample). A full ring overwrites its
// oldest sample only if it lies before t_h − window for the current candidate t_h (the hit time,
// else the time of the closest sample so far); otherwise the new sample is not stored (it still
// updates min_distance and the net crossing) and dropped_samples() counts it. After a hit,
// samples later than t_h + window are not stored either (not needed).

#include <Eigen/Core>
#include <limits>

#include "common/serialize.h"
#include "models/table.h"
#include "sim/shared_models.h"
#include "sim/world/world.h"  // Contact

namespace ttbot::sim {

struct StrokeRewardConfig {
  double alpha = 0.5;    ///< weight of R_p (eq. 15) [1]
  double beta = 0.5;     ///< weight of R_v (eq. 15) [1]
  double c_w = 50.0;     ///< time-weight decay c_w of eq. 14 [1/s]
  double window = 0.05;  ///< half-width of the window around t_h [s]
  double sigma_p = 0.1;  ///< distance scale σ_p of R_p [m]

  template <class A> void Serialize(A* a) {
    using common::Limits;
    a->Visit("alpha", &alpha, "weight of the position term R_p in R = alpha R_p + beta R_v", Limits::AtLeast(0.0));
    a->Visit("beta", &beta, "weight of the velocity-angle term R_v", Limits::AtLeast(0.0));
    a->Visit("c_w", &c_w, "decay of the time weights exp(-c_w |t - t_h|) [1/s]", Limits::AtLeast(0.0));
    a->Visit("window", &window, "half-width of the reward window around the hitting time [s]", Limits::Range(1e-3, 0.4));
    a->Visit("sigma_p", &sigma_p, "distance scale of the position term [m]", Limits::Range(1e-3, 1.0));
  }
};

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
  double reward = 0.0;            ///< R
  double reward_pos = 0.0;        ///< R_p
  double reward_vel = 0.0;        ///< R_v
  int window_samples = 0;         ///< samples in the window
  int gated_samples = 0;          ///< of those, racket moving toward the ball
};

class StrokeJudge {
 public:
  static constexpr int kCapacity = 512;  ///< samples (1.02 s at 500 Hz)

  /// `ball_radius` [m] for the landing tolerance.
  StrokeJudge(const TableConfig& table, const StrokeRewardConfig& config, double ball_radius = 0.020);

  void Reset();
  /// The ball's required velocity after the hit [m/s] (reference of R_v); any nonzero vector.
  void SetRequiredBallVelocity(const Eigen::Vector3d& velocity);
  /// One tick: ball centre position [m] and velocity [m/s], racket centre position and velocity.
  void AddSample(double t, const Eigen::Vector3d& ball_pos, const Eigen::Vector3d& ball_vel,
                 const Eigen::Vector3d& racket_pos, const Eigen::Vector3d& racket_vel);
  /// A ball contact of kind `kind` at time t [s], ball centre at `ball_pos` [m].
  void OnContact(double t, Contact kind, const Eigen::Vector3d& ball_pos);
  /// The outcome so far (the reward over the stored samples); may be called at any time.
  StrokeOutcome Finish() const;

  /// So far: the ball has touched the robot's racket; the reward's t_h (the hit time, else the
  /// time of the closest sample). Cheap, unlike Finish().
  bool hit() const { return out_.hit; }
  double reward_time() const { return CandidateHitTime(); }

  int64_t dropped_samples() const { return dropped_; }
  const StrokeRewardConfig& config() const { return config_; }

 private:
  struct Sample {
    double t;
    Eigen::Vector3d b, bd, r, rd;
  };
  double CandidateHitTime() const { return out_.hit ? out_.hit_time : out_.min_distance_time; }
  void Store(const Sample& s);

  TableConfig table_;
  StrokeRewardConfig config_;
  double ball_radius_;
  StrokeOutcome out_;
  Eigen::Vector3d required_ = Eigen::Vector3d::Zero();  // zero: none given
  Eigen::Vector3d ball_vel_after_hit_ = Eigen::Vector3d::Zero();  // zero: no sample after a hit yet
  bool have_prev_ = false;
  Eigen::Vector3d prev_ball_ = Eigen::Vector3d::Zero();
  bool crossed_ = false;
  Sample ring_[kCapacity];
  int head_ = 0;   // index of the oldest sample
  int count_ = 0;
  int64_t dropped_ = 0;
};

}  // namespace ttbot::sim
