// Plan checks: unsafe plans are refused with the right reason, index and time; infeasible but
// safe plans are flagged; safety takes precedence. References: the rest-to-rest quintic in
// closed form for joint limits, and an independent scan of the keep-out volume written from the
// header's definition of the checked points.
#include "planning/plan_checks.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <string>
#include <vector>

namespace ttbot::planning {
namespace {

using kinematics::JointVector;

struct Fixture {
  models::WamConfig wam;
  models::TableConfig table;
  models::RacketGeometry racket;
  PlanLimitsConfig limits;
};

JointState AtRest(const JointVector& q) {
  JointState s;
  s.q = q;
  return s;
}

// A posture found by damped least-squares IK for the blade centre at (−1.25, −0.2, 0.70): the
// blade is 6 cm below the playing surface, 0.12 m inside the table's end line, while the wrist
// (frames 5–7) stays behind the enlarged footprint (x < −1.42).
JointVector RacketIntoTablePosture() {
  JointVector q;
  q << 2.3000, -0.6922, -1.5064, 0.9789, -2.3480, 0.0203, -0.0740;
  return q;
}

// First sample at which any point of the header's list is in the keep-out volume, and which
// part (the first link 1..7 with a point inside, else the racket). Written from the header
// comment, not from plan_checks.cc: rim points r (cos kπ/4, sin kπ/4, 0) in the tool frame,
// handle and link interior points by linear interpolation.
struct GeometryHit {
  double time = -1.0;
  PlanIssue issue = PlanIssue::kNone;
  int link = -1;
};
GeometryHit ReferenceGeometryScan(const Quintic& plan, const Fixture& f) {
  const double hx = f.table.length / 2 + f.limits.footprint_margin, hy = f.table.width / 2 + f.limits.footprint_margin;
  const double top = f.table.height;
  const double rim_clearance =
      f.limits.racket_clearance + f.racket.half_thickness + f.racket.radius * (1.0 - std::cos(M_PI / 8));
  auto inside = [&](const Eigen::Vector3d& p, double clearance) {
    return std::abs(p.x()) <= hx && std::abs(p.y()) <= hy && p.z() <= top + clearance;
  };
  const int n = f.limits.segment_points;
  std::vector<double> times;
  for (int k = 0; k * f.limits.sample_step < plan.duration(); ++k) times.push_back(k * f.limits.sample_step);
  times.push_back(plan.duration());
  for (double t : times) {
    const auto fr = kinematics::WamForwardKinematics(plan.At(t).q, f.wam.base(), f.wam.tool());
    for (int i = 1; i <= 7; ++i) {
      const Eigen::Vector3d a = fr.frame[i - 1].translation(), b = fr.frame[i].translation();
      for (int m = 1; m <= n + 1; ++m)
        if (inside(a + (b - a) * (double(m) / (n + 1)), f.limits.link_clearance)) return {t, PlanIssue::kArmOverTable, i};
    }
    bool racket = false;
    for (int k = 0; k < 8; ++k) {
      const Eigen::Vector3d local(f.racket.radius * std::cos(k * M_PI / 4), f.racket.radius * std::sin(k * M_PI / 4), 0);
      racket |= inside(fr.tool * local, rim_clearance);
    }
    const Eigen::Vector3d fl = fr.frame[7].translation(), c = fr.tool.translation();
    for (int m = 1; m <= n; ++m) racket |= inside(fl + (c - fl) * (double(m) / (n + 1)), rim_clearance);
    if (racket) return {t, PlanIssue::kRacketOverTable, -1};
  }
  return {};
}

TEST(PlanChecksTest, PlanEndingBeyondAJointLimitIsRefusedAtTheFirstOffendingSample) {
  Fixture f;
  // Joint 7 (index 6) turns the blade about its handle, far from the table, to 2.99 rad: inside
  // the limit 3.0 but within the 0.05 rad margin.
  const JointVector q0 = f.wam.awaiting();
  JointVector q1 = q0;
  q1[6] = 2.99;
  const double T = 1.0;
  const Quintic plan(AtRest(q0), AtRest(q1), T);
  const PlanCheck c = CheckPlan(plan, f.wam, f.table, f.racket, f.limits);
  EXPECT_TRUE(c.feasible);
  EXPECT_FALSE(c.safe);
  EXPECT_EQ(c.reason, PlanIssue::kJointLimit);
  EXPECT_EQ(c.index, 6);
  EXPECT_STREQ(PlanIssueName(c.reason), "joint_limit");
  // Rest to rest: q(τ) = q0 + Δ (10τ³ − 15τ⁴ + 6τ⁵); the bound 3.0 − 0.05 = 2.95 is first
  // exceeded at the sample after the crossing time τ* (found by bisection here).
  const double delta = 2.99 - q0[6], bound = 3.0 - 0.05;
  auto q = [&](double tau) { return q0[6] + delta * tau * tau * tau * (10 - 15 * tau + 6 * tau * tau); };
  double lo = 0, hi = 1;
  for (int i = 0; i < 200; ++i) (q(0.5 * (lo + hi)) > bound ? hi : lo) = 0.5 * (lo + hi);
  const double expected = std::ceil(hi * T / 0.004) * 0.004;
  EXPECT_NEAR(c.time, expected, 1e-9);
  EXPECT_GT(c.value, bound);
  EXPECT_NEAR(c.value, q(c.time / T), 1e-12);
}

TEST(PlanChecksTest, LowerJointLimitAndAnUnsafeStartAreReportedAtTimeZero) {
  Fixture f;
  JointVector q0 = f.wam.awaiting();
  q0[1] = -2.0 + 0.01;  // joint 2 within the margin of its lower limit −2.0
  const PlanCheck c = CheckPlan(Quintic(AtRest(q0), AtRest(f.wam.awaiting()), 0.5), f.wam, f.table, f.racket, f.limits);
  EXPECT_FALSE(c.safe);
  EXPECT_EQ(c.reason, PlanIssue::kJointLimit);
  EXPECT_EQ(c.index, 1);
  EXPECT_EQ(c.time, 0.0);
  EXPECT_DOUBLE_EQ(c.value, -1.99);
}

TEST(PlanChecksTest, PlanDrivingTheRacketIntoTheTableIsRefused) {
  Fixture f;
  const JointVector q1 = RacketIntoTablePosture();
  // The construction: the blade centre of the end posture is over the table, below its top.
  const auto fr = kinematics::WamForwardKinematics(q1, f.wam.base(), f.wam.tool());
  const Eigen::Vector3d centre = fr.tool.translation();
  ASSERT_LT(std::abs(centre.x()), 1.37);
  ASSERT_LT(std::abs(centre.y()), 0.7625);
  ASSERT_LT(centre.z(), 0.76);
  for (int j = 0; j < 7; ++j) {
    ASSERT_GT(q1[j], f.wam.joint_lower[j] + f.limits.joint_margin);
    ASSERT_LT(q1[j], f.wam.joint_upper[j] - f.limits.joint_margin);
  }
  for (double T : {0.4, 1.0}) {
    const Quintic plan(AtRest(f.wam.awaiting()), AtRest(q1), T);
    const PlanCheck c = CheckPlan(plan, f.wam, f.table, f.racket, f.limits);
    EXPECT_FALSE(c.safe) << T;
    EXPECT_TRUE(c.reason == PlanIssue::kRacketOverTable || c.reason == PlanIssue::kArmOverTable) << PlanIssueName(c.reason);
    const GeometryHit ref = ReferenceGeometryScan(plan, f);
    EXPECT_EQ(c.reason, ref.issue) << T;
    if (c.reason == PlanIssue::kArmOverTable) EXPECT_EQ(c.index, ref.link);
    EXPECT_NEAR(c.time, ref.time, 1e-12) << T;
    EXPECT_LE(c.value, 0.76 + f.limits.link_clearance);
    if (c.reason == PlanIssue::kRacketOverTable) {
      EXPECT_GE(c.index, 0);
      EXPECT_LE(c.index, 8);
    }
  }
}

TEST(PlanChecksTest, ArmThroughTheTableIsRefusedAsArm) {
  Fixture f;
  // The arm hanging from the shoulder with the forearm folded up (J4 = 2.9) swings back to
  // vertical, its elbow dropping from z = 0.97 to 0.85 while the racket stays above 1.3 m. The
  // table is made to reach under the robot (length 4.2 m) and raised to 0.85 m so that the
  // elbow, not the racket, is what enters the keep-out volume (z ≤ 0.85 + 0.08).
  f.table.length = 4.2;
  f.table.height = 0.85;
  JointVector q0, q1;
  q0 << 0, 0.6, 0, 2.9, 0, 0, 0;
  q1 << 0, 0.0, 0, 2.9, 0, 0, 0;
  const Quintic plan(AtRest(q0), AtRest(q1), 0.6);
  const PlanCheck c = CheckPlan(plan, f.wam, f.table, f.racket, f.limits);
  const GeometryHit ref = ReferenceGeometryScan(plan, f);
  ASSERT_EQ(ref.issue, PlanIssue::kArmOverTable);  // the construction works
  ASSERT_GT(ref.time, 0.0);                        // and starts clear of the table
  EXPECT_FALSE(c.safe);
  EXPECT_TRUE(c.feasible);
  EXPECT_EQ(c.reason, PlanIssue::kArmOverTable);
  EXPECT_EQ(c.index, ref.link);
  EXPECT_NEAR(c.time, ref.time, 1e-12);
  EXPECT_LE(c.value, 0.85 + 0.08);
  EXPECT_GT(c.value, 0.85);
}

TEST(PlanChecksTest, FastPlanIsInfeasibleButSafeWithTheRightJoint) {
  Fixture f;
  // Joint 5 (index 4) at a constant 11 rad/s (limit 10) for 0.1 s: q̈ ≡ 0, so only velocity.
  JointState s = AtRest(f.wam.awaiting());
  s.qd[4] = 11.0;
  JointState e = s;
  e.q[4] += 1.1;
  const PlanCheck c = CheckPlan(Quintic(s, e, 0.1), f.wam, f.table, f.racket, f.limits);
  EXPECT_FALSE(c.feasible);
  EXPECT_TRUE(c.safe);
  EXPECT_EQ(c.reason, PlanIssue::kVelocityLimit);
  EXPECT_EQ(c.index, 4);
  EXPECT_NEAR(c.value, 11.0, 1e-9);

  // Rest to rest, Δq = 0.5 rad on joint 3 (index 2) in 0.1 s: peak q̇ = 15/8 · 0.5 / 0.1 = 9.375
  // rad/s (under 10), peak q̈ = 10/√3 · 0.5 / 0.01 = 288.7 rad/s² (over 200) at τ = (3 − √3)/6.
  JointVector q1 = f.wam.awaiting();
  q1[2] += 0.5;
  const PlanCheck a = CheckPlan(Quintic(AtRest(f.wam.awaiting()), AtRest(q1), 0.1), f.wam, f.table, f.racket, f.limits);
  EXPECT_FALSE(a.feasible);
  EXPECT_TRUE(a.safe);
  EXPECT_EQ(a.reason, PlanIssue::kAccelerationLimit);
  EXPECT_EQ(a.index, 2);
  EXPECT_NEAR(a.value, 10.0 / std::sqrt(3.0) * 50.0, 1e-6);
  const double tau = (3.0 - std::sqrt(3.0)) / 6.0;
  EXPECT_TRUE(std::abs(a.time - 0.1 * tau) < 1e-9 || std::abs(a.time - 0.1 * (1 - tau)) < 1e-9) << a.time;

  // Two joints over: the larger ratio is reported (joint 2 at 12 rad/s over joint 5 at 11).
  JointState s2 = s, e2 = e;
  s2.qd[1] = e2.qd[1] = 12.0;
  e2.q[1] += 1.2;
  const PlanCheck b = CheckPlan(Quintic(s2, e2, 0.1), f.wam, f.table, f.racket, f.limits);
  EXPECT_EQ(b.reason, PlanIssue::kVelocityLimit);
  EXPECT_EQ(b.index, 1);

  // The fraction applies: 9.375 rad/s fails at 0.9 of the limit.
  PlanLimitsConfig tight = f.limits;
  tight.velocity_fraction = 0.9;
  tight.acceleration_fraction = 2.0;
  const PlanCheck v = CheckPlan(Quintic(AtRest(f.wam.awaiting()), AtRest(q1), 0.1), f.wam, f.table, f.racket, tight);
  EXPECT_EQ(v.reason, PlanIssue::kVelocityLimit);
  EXPECT_EQ(v.index, 2);
  EXPECT_NEAR(v.value, 9.375, 1e-9);
}

TEST(PlanChecksTest, SafetyTakesPrecedenceOverFeasibility) {
  Fixture f;
  // Fast (infeasible) and ending inside the joint-7 margin: reported as the joint limit, with
  // feasible still false.
  JointVector q1 = f.wam.awaiting();
  q1[6] = 2.99;
  const PlanCheck c = CheckPlan(Quintic(AtRest(f.wam.awaiting()), AtRest(q1), 0.2), f.wam, f.table, f.racket, f.limits);
  EXPECT_FALSE(c.feasible);
  EXPECT_FALSE(c.safe);
  EXPECT_EQ(c.reason, PlanIssue::kJointLimit);
  EXPECT_EQ(c.index, 6);
  // Fast into the table: the geometry wins too.
  const PlanCheck g =
      CheckPlan(Quintic(AtRest(f.wam.awaiting()), AtRest(RacketIntoTablePosture()), 0.1), f.wam, f.table, f.racket, f.limits);
  EXPECT_FALSE(g.feasible);
  EXPECT_FALSE(g.safe);
  EXPECT_TRUE(g.reason == PlanIssue::kRacketOverTable || g.reason == PlanIssue::kArmOverTable);
}

TEST(PlanChecksTest, SlowPlanToANearbyPostureInTheAirIsFeasibleAndSafe) {
  Fixture f;
  JointVector q1 = f.wam.awaiting();
  q1 += (JointVector() << 0.1, -0.1, 0.1, -0.1, 0.1, -0.1, 0.1).finished();
  const Quintic plan(AtRest(f.wam.awaiting()), AtRest(q1), 0.8);
  const PlanCheck c = CheckPlan(plan, f.wam, f.table, f.racket, f.limits);
  EXPECT_TRUE(c.feasible);
  EXPECT_TRUE(c.safe);
  EXPECT_EQ(c.reason, PlanIssue::kNone);
  EXPECT_EQ(c.index, -1);
  EXPECT_STREQ(PlanIssueName(c.reason), "");
  EXPECT_EQ(ReferenceGeometryScan(plan, f).issue, PlanIssue::kNone);
}

// Not a check of behaviour: the cost of CheckPlan for a 0.4 s plan (101 samples), printed.
TEST(PlanChecksTest, TimingOfAFourTenthsSecondPlan) {
  Fixture f;
  JointVector q1 = f.wam.awaiting();
  q1 += (JointVector() << 0.3, -0.2, 0.2, -0.3, 0.2, -0.2, 0.2).finished();
  const Quintic plan(AtRest(f.wam.awaiting()), AtRest(q1), 0.4);
  std::vector<double> us;
  int safe = 0;
  for (int i = 0; i < 200; ++i) {
    const auto t0 = std::chrono::steady_clock::now();
    safe += CheckPlan(plan, f.wam, f.table, f.racket, f.limits).safe;
    us.push_back(std::chrono::duration<double, std::micro>(std::chrono::steady_clock::now() - t0).count());
  }
  std::nth_element(us.begin(), us.begin() + us.size() / 2, us.end());
  EXPECT_EQ(safe, 200);
  std::printf("CheckPlan, 0.4 s plan: median %.1f us\n", us[us.size() / 2]);
}

}  // namespace
}  // namespace ttbot::planning
