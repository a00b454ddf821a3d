#pragma once
// Fifth-order polynomial joint trajectory: the hitting movement of Mülling et al. (and of the
// anticipation paper's Fig. 1), one quintic per joint from the current state to the hitting
// state in a given time; the follow-through is a second Quintic chained at the end state.
//
// For each joint j (7 of them) and normalised time τ = t / T ∈ [0, 1], with the boundary data
//   p = [q0, q̇0 T, q̈0 T², q1, q̇1 T, q̈1 T²]
// the trajectory is written in the quintic Hermite basis,
//   q(τ) = q0 H0 + q̇0 T H1 + q̈0 T² H2 + q1 H3 + q̇1 T H4 + q̈1 T² H5,
//   H0 = 1 − 10τ³ + 15τ⁴ − 6τ⁵         H3 = 10τ³ − 15τ⁴ + 6τ⁵
//   H1 = τ − 6τ³ + 8τ⁴ − 3τ⁵           H4 = −4τ³ + 7τ⁴ − 3τ⁵
//   H2 = (τ² − 3τ³ + 3τ⁴ − τ⁵) / 2     H5 = (τ³ − 2τ⁴ + τ⁵) / 2
// q̇ = (Σ H'_k p_k) / T, q̈ = (Σ H''_k p_k) / T². This is the unique quintic that solves the
// 6×6 boundary system q(0) = q0, q̇(0) = q̇0, q̈(0) = q̈0, q(T) = q1, q̇(T) = q̇1, q̈(T) = q̈1.
// Why the Hermite form and not monomial coefficients: at τ = 0 and τ = 1 the basis values are
// small integers computed exactly, so the boundary states come back exactly (q) or to within
// the rounding of p_k / T^n (q̇, q̈), whereas Σ c_k t^k at t = T cancels large terms.
//
// Outside [0, T] the trajectory holds the boundary *position* with zero velocity and
// acceleration: a standing reference that a PD/ID controller can hold. It does not extrapolate
// the end velocity (that would run through the joint limits unchecked); a moving continuation
// past T is another Quintic (the follow-through) starting from End().
//
// Peaks(): the maximum of |q̇_j| and |q̈_j| over [0, T] per joint, analytically: |q̈| peaks at
// an end or at a root of the jerk (a quadratic, closed form); |q̇| peaks at an end or at a root
// of q̈ (a cubic), found on each interval between jerk roots, where q̈ is monotone, by
// bracketed Newton (bisection safeguard, bounded iterations) — exact to rounding, no sampling.
// The peaks are then rounded up by a bound on the rounding error (~1e-14 of the data's scale),
// so that they are upper bounds of every state Evaluate() returns, as a limit check needs.
//
// Fixed size (kinematics::kWamDof joints), no allocation anywhere.

#include <Eigen/Core>

#include "kinematics/wam_dh.h"

namespace ttbot::planning {

using kinematics::JointVector;  // (dim 7)

/// Position [rad], velocity [rad/s] and acceleration [rad/s²] of every joint.
struct JointState {
  JointVector q = JointVector::Zero();
  JointVector qd = JointVector::Zero();
  JointVector qdd = JointVector::Zero();
};

/// Per joint, max over t ∈ [0, T] of |q̇_j(t)| and |q̈_j(t)|, and a time where it is reached.
struct QuinticPeaks {
  JointVector velocity = JointVector::Zero();           ///< [rad/s]
  JointVector velocity_time = JointVector::Zero();      ///< [s] from the start
  JointVector acceleration = JointVector::Zero();       ///< [rad/s²]
  JointVector acceleration_time = JointVector::Zero();  ///< [s] from the start
};

class Quintic {
 public:
  static constexpr int kDof = kinematics::kWamDof;

  /// A trajectory that holds zero (duration 1 s); assign a real one before use.
  Quintic();
  /// From `start` at t = 0 to `end` at t = duration [s]. Throws std::invalid_argument unless
  /// duration is finite and > 0 (bad caller input; no allocation otherwise).
  Quintic(const JointState& start, const JointState& end, double duration);

  double duration() const { return duration_; }
  const JointState& start() const { return start_; }
  const JointState& end() const { return end_; }

  /// State at time t [s] from the start (see the header comment for t outside [0, T]). Any
  /// output pointer may be null.
  void Evaluate(double t, JointVector* q, JointVector* qd, JointVector* qdd) const;
  JointState At(double t) const;

  /// Analytic peaks of |q̇| and |q̈| over [0, T] (header comment).
  QuinticPeaks Peaks() const;

  /// Monomial coefficients in τ: q_j(τ) = Σ_k coefficients()(j, k) τ^k [rad], k = 0..5.
  const Eigen::Matrix<double, kDof, 6>& coefficients() const { return mono_; }

 private:
  JointState start_, end_;
  double duration_ = 1.0;
  Eigen::Matrix<double, kDof, 6> p_;     // Hermite data per joint (see the header comment)
  Eigen::Matrix<double, kDof, 6> mono_;  // the same polynomial in monomials of τ
};

}  // namespace ttbot::planning
