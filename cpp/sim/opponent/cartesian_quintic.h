#pragma once
// A fifth-order polynomial in 3-D from (p0, v0, a0) at τ = 0 to (p1, v1, a1) at τ = T: the
// opponent's racket path, segment by segment (continuous in position, velocity, acceleration).
//   p(τ) = Σ_k c_k τ^k,  c0 = p0, c1 = v0, c2 = a0/2,
//   c3 = (20 Δ − (8 v1 + 12 v0) T − (3 a0 − a1) T²) / (2 T³)
//   c4 = (−30 Δ + (14 v1 + 16 v0) T + (3 a0 − 2 a1) T²) / (2 T⁴)
//   c5 = (12 Δ − 6 (v1 + v0) T − (a0 − a1) T²) / (2 T⁵),   Δ = p1 − p0.
// Outside [0, T] it holds the end states (position at rest before 0 is p0 + v0 τ is not used:
// callers never evaluate before the start).

#include <Eigen/Core>
#include <algorithm>

namespace ttbot::sim {

class CartesianQuintic {
 public:
  CartesianQuintic() { c_.setZero(); }
  CartesianQuintic(const Eigen::Vector3d& p0, const Eigen::Vector3d& v0, const Eigen::Vector3d& a0,
                   const Eigen::Vector3d& p1, const Eigen::Vector3d& v1, const Eigen::Vector3d& a1, double T)
      : T_(T), p1_(p1), v1_(v1), a1_(a1) {
    const Eigen::Vector3d d = p1 - p0;
    c_.col(0) = p0;
    c_.col(1) = v0;
    c_.col(2) = 0.5 * a0;
    c_.col(3) = (20 * d - (8 * v1 + 12 * v0) * T - (3 * a0 - a1) * T * T) / (2 * T * T * T);
    c_.col(4) = (-30 * d + (14 * v1 + 16 * v0) * T + (3 * a0 - 2 * a1) * T * T) / (2 * T * T * T * T);
    c_.col(5) = (12 * d - 6 * (v1 + v0) * T - (a0 - a1) * T * T) / (2 * T * T * T * T * T);
  }

  double duration() const { return T_; }

  void Evaluate(double tau, Eigen::Vector3d* p, Eigen::Vector3d* v, Eigen::Vector3d* a) const {
    if (tau >= T_) {
      *p = p1_;
      *v = v1_;
      *a = a1_;
      return;
    }
    tau = std::max(tau, 0.0);
    *p = c_.col(0) + tau * (c_.col(1) + tau * (c_.col(2) + tau * (c_.col(3) + tau * (c_.col(4) + tau * c_.col(5)))));
    *v = c_.col(1) + tau * (2 * c_.col(2) + tau * (3 * c_.col(3) + tau * (4 * c_.col(4) + tau * 5 * c_.col(5))));
    *a = 2 * c_.col(2) + tau * (6 * c_.col(3) + tau * (12 * c_.col(4) + tau * 20 * c_.col(5)));
  }

 private:
  Eigen::Matrix<double, 3, 6> c_;
  double T_ = 1.0;
  Eigen::Vector3d p1_ = Eigen::Vector3d::Zero(), v1_ = Eigen::Vector3d::Zero(), a1_ = Eigen::Vector3d::Zero();
};

}  // namespace ttbot::sim
