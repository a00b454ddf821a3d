#pragma once
// The striking-point paper's reward of one stroke (Huang et al., IROS 2015, Sec. III-B.1, eqs.
// 10–15; ALGORITHMS.md part B), over samples of the ball and the racket around the predicted
// striking time t_h:
//
//   w(t, t_h)  = exp{−c_w |t − t_h|}                                               (eq. 14)
//   f_p(b, r)  = exp{−½ (p_b − p_r)ᵀ Σ_p (p_b − p_r)},  Σ_p = diag(sigma_p_inv2)    (eq. 12)
//   f_v(b, r)  = −v_bᵀ v_r / sqrt((v_bᵀ v_b)(v_rᵀ v_r))                              (eq. 13)
//   R_p = Σ_t f_p w / Σ_t w,   R_v = Σ_t f_v w / Σ_t w                              (eqs. 10, 11)
//   R   = α R_p + β R_v                                                             (eq. 15)
//
// The sums run over the samples where the racket moves towards the incoming ball: the paper's
// v_ry(t) < 0, its Y axis being ttbot's x with the robot at −x, so here v_r,x > 0; and the ball
// is the incoming one, v_b,x < 0 (after the hit there is no incoming ball; a missed ball stays
// incoming and keeps counting). Numerator and normaliser share these samples, as in eqs. 10–11.
//
// One departure, numerical only: samples whose weight is below `weight_floor` (1e-4 of the
// weight at t_h; |t − t_h| beyond Horizon() = ln(1/weight_floor) / c_w, 0.18 s by default) are
// left out, so a stroke's reward is settled a finite time after t_h. No sample of the default
// stroke is that far out with a weight that matters: the truncated sums differ from the full
// ones by less than weight_floor relative (tested).
//
// The same equations serve two sources: the robot's own data (racket by forward kinematics of
// the measured joints, ball from perception; robot/own_stroke_reward.h), which the striking
// database learns from, and the simulator's truth (sim/world/stroke_judge.h), kept for comparison.
//
// Storage: a ring of kCapacity counted samples, no allocation per sample; a full ring overwrites
// its oldest (overwritten() counts them: at 500 Hz the ring holds 2 s of counted samples).

#include <Eigen/Core>
#include <array>
#include <cmath>
#include <cstdint>
#include <limits>

#include "common/serialize.h"

namespace ttbot::prediction {

struct StrikingRewardConfig {
  double alpha = 0.5;  ///< α of eq. (15) (the paper gives none)
  double beta = 0.5;   ///< β of eq. (15)
  double c_w = 50.0;   ///< c_w of eq. (14) [1/s]: the weight halves every 14 ms from t_h
  /// Σ_p diagonal [1/m²] (eq. 12): 10 cm per axis, the blade's radius scale. The paper's database
  /// kernel is this f_p (Sec. II-B), so strike.striking.sigma_h_inv2 has the same default.
  std::array<double, 3> sigma_p_inv2 = {100.0, 100.0, 100.0};
  double weight_floor = 1e-4;  ///< samples weighing less (relative to t_h's) are left out

  /// Past |t − t_h| beyond this the weights are below weight_floor [s].
  double Horizon() const { return std::log(1.0 / weight_floor) / c_w; }

  template <class A> void Serialize(A* a) {
    using common::Limits;
    a->Visit("alpha", &alpha, "alpha of eq. (15): weight of the position term R_p", Limits::AtLeast(0.0));
    a->Visit("beta", &beta, "beta of eq. (15): weight of the velocity term R_v", Limits::AtLeast(0.0));
    a->Visit("c_w", &c_w, "c_w of eq. (14): decay of the time weights exp(-c_w |t - t_h|) [1/s]",
             Limits::Range(1e-2, 1e5));
    a->Visit("sigma_p_inv2", &sigma_p_inv2,
             "diagonal of Sigma_p (eq. 12), the precision of the ball-racket distance [1/m^2]",
             Limits::Range(1e-3, 1e6));
    a->Visit("weight_floor", &weight_floor,
             "samples whose time weight is below this are left out of the sums (a truncation)",
             Limits::Range(1e-15, 0.5));
  }
};

struct StrikingRewardValue {
  double reward = 0.0;      ///< R (0 without a counted sample)
  double reward_pos = 0.0;  ///< R_p
  double reward_vel = 0.0;  ///< R_v
  double t_h = 0.0;         ///< the striking time the weights are centred on [s]
  int samples = 0;          ///< counted samples in the sums
};

class StrikingReward {
 public:
  static constexpr int kCapacity = 1024;

  explicit StrikingReward(const StrikingRewardConfig& config = {});

  void Reset();
  /// The racket moves towards the incoming ball (the sums' condition).
  static bool Counts(const Eigen::Vector3d& ball_vel, const Eigen::Vector3d& racket_vel) {
    return racket_vel.x() > 0.0 && ball_vel.x() < 0.0;
  }
  /// One sample: ball centre position [m] and velocity [m/s], racket centre position and
  /// velocity, at time t [s]; stored only if it counts.
  void AddSample(double t, const Eigen::Vector3d& ball_pos, const Eigen::Vector3d& ball_vel,
                 const Eigen::Vector3d& racket_pos, const Eigen::Vector3d& racket_vel);
  /// Eqs. 10–15 around t_h over the stored samples up to time `until` (the incoming ball's end,
  /// when the caller knows it better than the samples' velocities tell).
  StrikingRewardValue Evaluate(double t_h, double until = std::numeric_limits<double>::infinity()) const;
  /// The time of the stored sample with the largest f_p (the closest approach in the Σ_p metric)
  /// at or before `before`; NaN with none.
  double ClosestTime(double before) const;

  int stored() const { return count_; }
  int64_t overwritten() const { return overwritten_; }
  const StrikingRewardConfig& config() const { return config_; }

 private:
  struct Sample {
    double t;
    double f_p, f_v;  // eqs. 12 and 13, fixed at the sample
  };
  StrikingRewardConfig config_;
  Eigen::Array3d sigma_p_inv2_;
  std::array<Sample, kCapacity> ring_;
  int head_ = 0;  // oldest
  int count_ = 0;
  int64_t overwritten_ = 0;
};

}  // namespace ttbot::prediction
