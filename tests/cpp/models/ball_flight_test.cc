// The flight model's sensitivities against central finite differences of the flight model
// itself: ∂a/∂v and ∂a/∂ω of BallAcceleration, (∂a/∂v)Φ, the RK4 step's Jacobian and the tangent
// carried over a whole flight; the stepped states equal FlightStepRk4 bit for bit; analytic
// cases (no air: a = −g e_z, the step's Jacobian is that of uniform motion).
#include "models/ball_flight.h"

#include <gtest/gtest.h>

#include <functional>
#include <vector>

namespace ttbot::models {
namespace {

using Eigen::Matrix3d;
using Eigen::Vector3d;

// Central differences of f: R³ → R³ at x with step h, one column per coordinate.
Matrix3d FiniteDifference(const std::function<Vector3d(const Vector3d&)>& f, const Vector3d& x, double h) {
  Matrix3d d;
  for (int j = 0; j < 3; ++j) {
    Vector3d xp = x, xm = x;
    xp(j) += h;
    xm(j) -= h;
    d.col(j) = (f(xp) - f(xm)) / (2 * h);
  }
  return d;
}

struct Point {
  Vector3d v, w;
};
// Serve-like, smash-like and slow states; topspin, backspin, sidespin and none.
const std::vector<Point>& Points() {
  static const std::vector<Point> points = {
      {{-6.0, 0.4, -1.5}, {10.0, -45.0, 20.0}},
      {{12.0, -1.0, 2.0}, {0.0, 150.0, 0.0}},
      {{0.3, 0.2, -0.1}, {-30.0, 0.0, 80.0}},
      {{-2.0, 3.0, 4.0}, {0.0, 0.0, 0.0}},
  };
  return points;
}

// Scale of a 3×3 matrix for relative tolerances.
double Scale(const Matrix3d& m) { return 1.0 + m.norm(); }

TEST(BallFlightTest, AccelerationJacobiansMatchFiniteDifferences) {
  const BallCoefficients c;
  for (const Point& p : Points()) {
    double speed = 0;
    BallAcceleration(p.v, p.w, c, &speed);
    EXPECT_EQ(speed, p.v.norm());
    const Matrix3d A = BallAccelerationJacobianVel(p.v, speed, p.w, c);
    const Matrix3d B = BallAccelerationJacobianSpin(p.v, c);
    const Matrix3d dA = FiniteDifference([&](const Vector3d& v) { return BallAcceleration(v, p.w, c); }, p.v, 1e-6);
    const Matrix3d dB = FiniteDifference([&](const Vector3d& w) { return BallAcceleration(p.v, w, c); }, p.w, 1e-4);
    EXPECT_LT((A - dA).norm(), 1e-8 * Scale(A)) << p.v.transpose() << "\n" << A << "\n" << dA;
    EXPECT_LT((B - dB).norm(), 1e-8 * Scale(B)) << p.v.transpose() << "\n" << B << "\n" << dB;
  }
}

TEST(BallFlightTest, JacobianTimesIsTheJacobianApplied) {
  const BallCoefficients c;
  Matrix3d phi;
  phi << 0.3, -1.2, 0.0, 2.0, 0.7, -0.4, 0.1, 0.0, 1.5;
  for (const Point& p : Points()) {
    const double speed = p.v.norm();
    const Matrix3d expected = BallAccelerationJacobianVel(p.v, speed, p.w, c) * phi;
    const Matrix3d q = BallAccelerationJacobianTimes(p.v, speed, p.w, c, phi);
    EXPECT_LT((q - expected).norm(), 1e-13 * Scale(expected)) << p.v.transpose();
  }
}

TEST(BallFlightTest, AtRestOnlyMagnusIsLeftInTheVelocityJacobian) {
  // ‖v‖ v is differentiable at v = 0 with derivative 0; ω × v gives k_M [ω]ₓ.
  const BallCoefficients c;
  const Vector3d w(10.0, -20.0, 5.0);
  const Matrix3d A = BallAccelerationJacobianVel(Vector3d::Zero(), 0.0, w, c);
  EXPECT_TRUE(A.allFinite());
  EXPECT_LT((A - c.k_magnus * CrossMatrix(w)).norm(), 1e-15);
  EXPECT_EQ(CrossMatrix(w) * Vector3d(1, 2, 3), w.cross(Vector3d(1, 2, 3)));
}

// ∂x⁺/∂x of one step, x = (p, v, ω), by central differences of FlightStepRk4: columns of v
// (step hv) and of ω (step hw); rows p⁺ (0..2) and v⁺ (3..5).
Eigen::Matrix<double, 6, 6> StepDifference(const BallCoefficients& c, const BallState& s, double dt) {
  Eigen::Matrix<double, 6, 6> d;
  for (int j = 0; j < 6; ++j) {
    const double h = j < 3 ? 1e-6 : 1e-4;
    BallState sp = s, sm = s;
    (j < 3 ? sp.vel : sp.spin)(j % 3) += h;
    (j < 3 ? sm.vel : sm.spin)(j % 3) -= h;
    FlightStepRk4(c, dt, &sp);
    FlightStepRk4(c, dt, &sm);
    d.col(j) << (sp.pos - sm.pos) / (2 * h), (sp.vel - sm.vel) / (2 * h);
  }
  return d;
}

TEST(BallFlightTest, StepJacobianMatchesFiniteDifferencesAndTheStepItself) {
  const BallCoefficients c;
  for (double dt : {0.001, 0.004, 0.02}) {
    for (const Point& p : Points()) {
      BallState s;
      s.pos = Vector3d(-0.5, 0.2, 1.0);
      s.vel = p.v;
      s.spin = p.w;
      BallState plain = s, stepped = s;
      FlightStepRk4(c, dt, &plain);
      FlightStepJacobian J;
      FlightStepRk4Jacobian(c, dt, &stepped, &J);
      EXPECT_EQ(stepped.pos, plain.pos);  // bit for bit
      EXPECT_EQ(stepped.vel, plain.vel);
      EXPECT_EQ(stepped.spin, plain.spin);
      const Eigen::Matrix<double, 6, 6> d = StepDifference(c, s, dt);
      const auto check = [&](const Matrix3d& block, const Matrix3d& fd, const char* name) {
        EXPECT_LT((block - fd).norm(), 1e-8 * Scale(block)) << name << " dt " << dt << " v " << p.v.transpose()
                                                            << "\n" << block << "\n" << fd;
      };
      check(J.pos_vel, d.topLeftCorner<3, 3>(), "pos_vel");
      check(J.vel_vel, d.bottomLeftCorner<3, 3>(), "vel_vel");
      check(J.pos_spin, d.topRightCorner<3, 3>(), "pos_spin");
      check(J.vel_spin, d.bottomRightCorner<3, 3>(), "vel_spin");
    }
  }
}

// The spin-free step (a filter without spin) is the full step with k_M = 0, bit for bit, and
// leaves the ω columns alone.
TEST(BallFlightTest, SpinFreeStepIsTheStepWithoutMagnus) {
  const BallCoefficients c;  // k_M ≠ 0 and a spin: both ignored by the spin-free step
  BallCoefficients c0 = c;
  c0.k_magnus = 0.0;
  BallState s;
  s.vel = Vector3d(-6.0, 0.4, -1.5);
  s.spin = Vector3d(10.0, -45.0, 20.0);
  BallState full = s, spin_free = s;
  FlightStepJacobian J_full, J_free;
  J_free.pos_spin = J_free.vel_spin = Matrix3d::Constant(7.0);
  FlightStepRk4Jacobian(c0, 0.004, &full, &J_full);
  FlightStepRk4Jacobian(c, 0.004, &spin_free, &J_free, /*magnus=*/false);
  EXPECT_EQ(spin_free.pos, full.pos);
  EXPECT_EQ(spin_free.vel, full.vel);
  EXPECT_EQ(J_free.pos_vel, J_full.pos_vel);
  EXPECT_EQ(J_free.vel_vel, J_full.vel_vel);
  EXPECT_EQ(J_free.pos_spin, Matrix3d::Constant(7.0));
  EXPECT_EQ(J_free.vel_spin, Matrix3d::Constant(7.0));
  EXPECT_EQ(J_full.vel_spin, Matrix3d::Zero());  // k_M = 0: the spin does not enter
  EXPECT_EQ(BallAccelerationNoMagnus(s.vel, c), BallAcceleration(s.vel, s.spin, c0));
}

TEST(BallFlightTest, WithoutAirTheStepIsUniformlyAccelerated) {
  BallCoefficients c;
  c.k_drag = 0.0;
  c.k_magnus = 0.0;
  BallState s;
  s.pos = Vector3d(0.1, 0.2, 1.0);
  s.vel = Vector3d(-5.0, 1.0, 2.0);
  s.spin = Vector3d(0.0, 50.0, 0.0);
  const double dt = 0.01;
  FlightStepJacobian J;
  BallState e = s;
  FlightStepRk4Jacobian(c, dt, &e, &J);
  const Vector3d g(0, 0, -c.gravity);
  EXPECT_LT((e.pos - (s.pos + dt * s.vel + 0.5 * dt * dt * g)).norm(), 1e-15);
  EXPECT_LT((e.vel - (s.vel + dt * g)).norm(), 1e-15);
  EXPECT_LT((J.pos_vel - dt * Matrix3d::Identity()).norm(), 1e-17);
  EXPECT_EQ(J.vel_vel, Matrix3d::Identity());
  EXPECT_EQ(J.pos_spin, Matrix3d::Zero());
  EXPECT_EQ(J.vel_spin, Matrix3d::Zero());
}

// The tangent carried over a whole flight is ∂p(T)/∂v₀ of the integrated flight, and agrees
// with the chained step Jacobians (the two forms compute one derivative).
TEST(BallFlightTest, TangentOverAFlightMatchesFiniteDifferencesAndChainedJacobians) {
  const BallCoefficients c;
  const double dt = 0.004;
  const int n = 110;  // 0.44 s, a return's flight
  for (const Point& p : Points()) {
    BallState s;
    s.pos = Vector3d(-1.6, 0.1, 1.0);
    s.vel = p.v;
    s.spin = p.w;
    BallState plain = s, tangent = s, chained = s;
    Matrix3d phi_p = Matrix3d::Zero(), phi_v = Matrix3d::Identity();
    Matrix3d chain_p = Matrix3d::Zero(), chain_v = Matrix3d::Identity();  // ∂(p, v)/∂v₀ by F products
    for (int k = 0; k < n; ++k) {
      FlightStepRk4(c, dt, &plain);
      FlightStepRk4Tangent(c, dt, &tangent, &phi_p, &phi_v);
      FlightStepJacobian J;
      FlightStepRk4Jacobian(c, dt, &chained, &J);
      chain_p = (chain_p + J.pos_vel * chain_v).eval();
      chain_v = (J.vel_vel * chain_v).eval();
    }
    EXPECT_EQ(tangent.pos, plain.pos);  // bit for bit
    EXPECT_EQ(tangent.vel, plain.vel);
    const Matrix3d fd = FiniteDifference(
        [&](const Vector3d& v0) {
          BallState b = s;
          b.vel = v0;
          IntegrateFlight(c, dt, n, &b);
          return Vector3d(b.pos);
        },
        s.vel, 1e-5);
    EXPECT_LT((phi_p - fd).norm(), 1e-7 * Scale(phi_p)) << p.v.transpose() << "\n" << phi_p << "\n" << fd;
    EXPECT_LT((phi_p - chain_p).norm(), 1e-12 * Scale(phi_p)) << p.v.transpose();
    EXPECT_LT((phi_v - chain_v).norm(), 1e-12 * Scale(phi_v)) << p.v.transpose();
  }
}

}  // namespace
}  // namespace ttbot::models
