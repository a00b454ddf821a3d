// Quintic joint plans against independent references: the boundary conditions themselves, a
// 6×6 monomial boundary system solved by Eigen in t (not τ), and dense sampling for the peaks.
#include "planning/quintic.h"

#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <random>
#include <stdexcept>

namespace ttbot::planning {
namespace {

JointState RandomState(std::mt19937_64* rng, double q_scale, double qd_scale, double qdd_scale) {
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  JointState s;
  for (int j = 0; j < Quintic::kDof; ++j) {
    s.q[j] = q_scale * u(*rng);
    s.qd[j] = qd_scale * u(*rng);
    s.qdd[j] = qdd_scale * u(*rng);
  }
  return s;
}

// Coefficients c_0..c_5 of q(t) = Σ c_k t^k (t in seconds, not normalised) from the six
// boundary equations, solved by LU: the reference the Hermite form must agree with.
Eigen::Matrix<double, 6, 1> SolveBoundarySystem(double q0, double v0, double a0, double q1, double v1, double a1,
                                                double T) {
  Eigen::Matrix<double, 6, 6> A = Eigen::Matrix<double, 6, 6>::Zero();
  Eigen::Matrix<double, 6, 1> rhs;
  // Rows: q(0), q̇(0), q̈(0), q(T), q̇(T), q̈(T).
  A(0, 0) = 1;
  A(1, 1) = 1;
  A(2, 2) = 2;
  for (int k = 0; k < 6; ++k) {
    A(3, k) = std::pow(T, k);
    if (k >= 1) A(4, k) = k * std::pow(T, k - 1);
    if (k >= 2) A(5, k) = k * (k - 1) * std::pow(T, k - 2);
  }
  rhs << q0, v0, a0, q1, v1, a1;
  return A.fullPivLu().solve(rhs);
}

double PolyValue(const Eigen::Matrix<double, 6, 1>& c, double t, int derivative) {
  double sum = 0.0;
  for (int k = derivative; k < 6; ++k) {
    double f = 1.0;
    for (int i = 0; i < derivative; ++i) f *= (k - i);
    sum += f * c[k] * std::pow(t, k - derivative);
  }
  return sum;
}

TEST(QuinticTest, BoundaryConditionsAreMetForRandomStatesAndDurations) {
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> dur(0.05, 2.0);
  for (int trial = 0; trial < 200; ++trial) {
    const JointState a = RandomState(&rng, 2.0, 5.0, 50.0), b = RandomState(&rng, 2.0, 5.0, 50.0);
    const double T = dur(rng);
    const Quintic plan(a, b, T);
    const JointState s0 = plan.At(0.0), s1 = plan.At(T);
    for (int j = 0; j < Quintic::kDof; ++j) {
      EXPECT_NEAR(s0.q[j], a.q[j], 1e-12) << "trial " << trial << " joint " << j;
      EXPECT_NEAR(s0.qd[j], a.qd[j], 1e-12);
      EXPECT_NEAR(s0.qdd[j], a.qdd[j], 1e-12);
      EXPECT_NEAR(s1.q[j], b.q[j], 1e-12);
      EXPECT_NEAR(s1.qd[j], b.qd[j], 1e-12);
      EXPECT_NEAR(s1.qdd[j], b.qdd[j], 1e-12);
    }
    EXPECT_EQ(plan.duration(), T);
  }
}

TEST(QuinticTest, InteriorMatchesIndependentlySolvedCoefficientSystem) {
  std::mt19937_64 rng(11);
  std::uniform_real_distribution<double> dur(0.1, 1.5);
  for (int trial = 0; trial < 50; ++trial) {
    const JointState a = RandomState(&rng, 2.0, 3.0, 20.0), b = RandomState(&rng, 2.0, 3.0, 20.0);
    const double T = dur(rng);
    const Quintic plan(a, b, T);
    for (int j = 0; j < Quintic::kDof; ++j) {
      const auto c = SolveBoundarySystem(a.q[j], a.qd[j], a.qdd[j], b.q[j], b.qd[j], b.qdd[j], T);
      // Scales of q, q̇, q̈ over the plan for a relative tolerance of the LU reference.
      for (double f : {0.1, 0.25, 0.5, 0.7, 0.93}) {
        const double t = f * T;
        const JointState s = plan.At(t);
        EXPECT_NEAR(s.q[j], PolyValue(c, t, 0), 1e-9 * (1 + std::abs(PolyValue(c, t, 0)))) << trial << " " << j << " " << f;
        EXPECT_NEAR(s.qd[j], PolyValue(c, t, 1), 1e-9 * (1 + std::abs(PolyValue(c, t, 1))) / T);
        EXPECT_NEAR(s.qdd[j], PolyValue(c, t, 2), 1e-9 * (1 + std::abs(PolyValue(c, t, 2))) / (T * T));
      }
      // The monomial coefficients in τ are c_k T^k.
      for (int k = 0; k < 6; ++k)
        EXPECT_NEAR(plan.coefficients()(j, k), c[k] * std::pow(T, k), 1e-8 * (1 + std::abs(c[k] * std::pow(T, k))));
    }
  }
}

TEST(QuinticTest, EvaluateWithNullOutputsAgreesWithAt) {
  std::mt19937_64 rng(3);
  const Quintic plan(RandomState(&rng, 1, 1, 1), RandomState(&rng, 1, 1, 1), 0.4);
  const JointState s = plan.At(0.13);
  JointVector q, qd, qdd;
  plan.Evaluate(0.13, &q, nullptr, nullptr);
  plan.Evaluate(0.13, nullptr, &qd, nullptr);
  plan.Evaluate(0.13, nullptr, nullptr, &qdd);
  EXPECT_EQ(q, s.q);
  EXPECT_EQ(qd, s.qd);
  EXPECT_EQ(qdd, s.qdd);
}

// Dense sampling: the analytic peak is at least every sampled |q̇|, |q̈| and within 1e-9 of the
// sampled maximum (the sampling error near a smooth peak is O(h²)).
void ExpectPeaksMatchSampling(const Quintic& plan, const std::string& label) {
  const QuinticPeaks p = plan.Peaks();
  const int n = 200000;
  const double T = plan.duration();
  JointVector vmax = JointVector::Zero(), amax = JointVector::Zero();
  JointVector qd, qdd;
  for (int i = 0; i <= n; ++i) {
    plan.Evaluate(T * i / n, nullptr, &qd, &qdd);
    vmax = vmax.cwiseMax(qd.cwiseAbs());
    amax = amax.cwiseMax(qdd.cwiseAbs());
  }
  for (int j = 0; j < Quintic::kDof; ++j) {
    EXPECT_GE(p.velocity[j], vmax[j]) << label << " joint " << j;
    EXPECT_GE(p.acceleration[j], amax[j]) << label << " joint " << j;
    // Relative, with a floor of 1e-9 rad/s (rad/s²) for peaks that are rounding noise.
    EXPECT_LE(p.velocity[j] - vmax[j], 1e-9 * std::max(vmax[j], 1.0)) << label << " joint " << j;
    EXPECT_LE(p.acceleration[j] - amax[j], 1e-9 * std::max(amax[j], 1.0)) << label << " joint " << j;
    // The reported time reaches the reported value.
    const JointState at_v = plan.At(p.velocity_time[j]), at_a = plan.At(p.acceleration_time[j]);
    EXPECT_NEAR(std::abs(at_v.qd[j]), p.velocity[j], 1e-9 * (1 + p.velocity[j])) << label << " joint " << j;
    EXPECT_NEAR(std::abs(at_a.qdd[j]), p.acceleration[j], 1e-9 * (1 + p.acceleration[j])) << label << " joint " << j;
    EXPECT_GE(p.velocity_time[j], 0.0);
    EXPECT_LE(p.velocity_time[j], T);
  }
}

TEST(QuinticTest, PeaksMatchDenseSampling) {
  std::mt19937_64 rng(5);
  std::uniform_real_distribution<double> dur(0.1, 1.0);
  for (int trial = 0; trial < 30; ++trial) {
    const double T = dur(rng);
    ExpectPeaksMatchSampling(Quintic(RandomState(&rng, 2, 4, 40), RandomState(&rng, 2, 4, 40), T),
                             "random " + std::to_string(trial));
  }
  // Rest to rest (the peak velocity is the mid-point 15/8 Δq / T, the acceleration 10/√3 Δq/T²).
  JointState a, b;
  b.q.setConstant(1.0);
  const Quintic rest(a, b, 0.5);
  ExpectPeaksMatchSampling(rest, "rest to rest");
  const QuinticPeaks p = rest.Peaks();
  for (int j = 0; j < Quintic::kDof; ++j) {
    EXPECT_NEAR(p.velocity[j], 15.0 / 8.0 / 0.5, 1e-10);
    EXPECT_NEAR(p.velocity_time[j], 0.25, 1e-12);
    EXPECT_NEAR(p.acceleration[j], 10.0 / std::sqrt(3.0) / 0.25, 1e-9);
  }
  // Degenerate shapes: a cubic (q̈ linear, no jerk root), a constant velocity, standing still,
  // and a peak at the end state.
  JointState c0, c1;
  c0.qd.setConstant(1.0);
  c1.q.setConstant(0.5);
  c1.qd.setConstant(1.0);
  ExpectPeaksMatchSampling(Quintic(c0, c1, 0.5), "constant velocity");
  ExpectPeaksMatchSampling(Quintic(JointState{}, JointState{}, 0.3), "standing");
  JointState e0, e1;
  e1.q.setConstant(0.2);
  e1.qd.setConstant(3.0);
  e1.qdd.setConstant(30.0);
  ExpectPeaksMatchSampling(Quintic(e0, e1, 0.3), "peak at the end");
}

TEST(QuinticTest, OutsideTheIntervalHoldsTheNearerBoundaryPositionAtRest) {
  std::mt19937_64 rng(9);
  const JointState a = RandomState(&rng, 1, 2, 10), b = RandomState(&rng, 1, 2, 10);
  const Quintic plan(a, b, 0.4);
  for (double t : {-1.0, -1e-9}) {
    const JointState s = plan.At(t);
    EXPECT_EQ(s.q, a.q) << t;
    EXPECT_TRUE(s.qd.isZero(0.0));
    EXPECT_TRUE(s.qdd.isZero(0.0));
  }
  for (double t : {0.4 + 1e-9, 5.0}) {
    const JointState s = plan.At(t);
    EXPECT_EQ(s.q, b.q) << t;
    EXPECT_TRUE(s.qd.isZero(0.0));
    EXPECT_TRUE(s.qdd.isZero(0.0));
  }
}

TEST(QuinticTest, RejectsBadDurations) {
  EXPECT_THROW(Quintic(JointState{}, JointState{}, 0.0), std::invalid_argument);
  EXPECT_THROW(Quintic(JointState{}, JointState{}, -1.0), std::invalid_argument);
  EXPECT_THROW(Quintic(JointState{}, JointState{}, std::nan("")), std::invalid_argument);
  EXPECT_THROW(Quintic(JointState{}, JointState{}, INFINITY), std::invalid_argument);
  EXPECT_EQ(Quintic().duration(), 1.0);
  EXPECT_TRUE(Quintic().At(0.5).q.isZero(0.0));
}

}  // namespace
}  // namespace ttbot::planning
