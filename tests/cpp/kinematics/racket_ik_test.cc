// Racket IK: round trips through forward kinematics, the virtual hitting plane reachable from the
// awaiting pose, a clear refusal of an unreachable target, the velocity map against a finite
// difference of FK, and an allocation-free Solve. Rates and timings are printed for the record.
#include "kinematics/racket_ik.h"

#include <gtest/gtest.h>

#include "support/allocation_counter.h"

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <new>
#include <random>
#include <vector>


namespace ttbot::kinematics {
namespace {

using Eigen::Vector3d;

double Angle(const Vector3d& a, const Vector3d& b) { return std::atan2(a.cross(b).norm(), a.dot(b)); }

// +x tilted up (towards +z) by `up` and sideways (towards +y) by `side` [rad].
Vector3d TiltedNormal(double up, double side) {
  return Vector3d(std::cos(up) * std::cos(side), std::cos(up) * std::sin(side), std::sin(up));
}

void ExpectSolved(const RacketIk& ik, const IkResult& r, const Vector3d& p, const Vector3d& n) {
  Vector3d p_sol, n_sol;
  ik.RacketPose(r.q, &p_sol, &n_sol);
  EXPECT_LE((p_sol - p).norm(), ik.config().position_tolerance * (1 + 1e-9));
  EXPECT_LE(Angle(n_sol, n.normalized()), ik.config().normal_tolerance * (1 + 1e-9));
  EXPECT_NEAR(r.position_error, (p_sol - p).norm(), 1e-12);
  for (int i = 0; i < kWamDof; ++i) {
    EXPECT_GE(r.q[i], ik.lower()[i] - 1e-12) << "joint " << i + 1;
    EXPECT_LE(r.q[i], ik.upper()[i] + 1e-12) << "joint " << i + 1;
  }
}

struct Percentiles {
  double median, p99, max;
};
Percentiles Summarise(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  return {v[v.size() / 2], v[std::min(v.size() - 1, v.size() * 99 / 100)], v.back()};
}

// Distributions of q, each clipped 0.1 rad inside the limits: awaiting + U(−0.5, 0.5) and
// awaiting + U(−1, 1) rad per joint (the hitting region around the awaiting posture), and
// uniform over the whole range (poses all around the robot). Solved from awaiting, rest =
// awaiting; a solution need not be the q drawn (2 redundant DoF, other branches).
TEST(RacketIk, RoundTripAtRandomReachableStates) {
  const models::WamConfig wam;
  const RacketIk ik(wam, RacketIkConfig{});
  struct Distribution {
    const char* name;
    double half_width;  // around awaiting [rad]; 0: the whole range
    double required;    // convergence fraction
  };
  const Distribution distributions[] = {{"awaiting +- 0.5 rad", 0.5, 0.99}, {"awaiting +- 1 rad", 1.0, 0.98},
                                        {"whole joint range", 0.0, 0.95}};
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  for (const Distribution& d : distributions) {
    const int kTrials = 1000;
    int ok = 0;
    std::vector<double> iterations;
    for (int trial = 0; trial < kTrials; ++trial) {
      JointVector q;
      for (int i = 0; i < kWamDof; ++i) {
        const double lo = wam.joint_lower[i] + 0.1, hi = wam.joint_upper[i] - 0.1;
        q[i] = d.half_width > 0 ? std::clamp(wam.awaiting_q[i] + d.half_width * (2 * unit(rng) - 1), lo, hi)
                                : lo + (hi - lo) * unit(rng);
      }
      Vector3d p, n;
      ik.RacketPose(q, &p, &n);
      const IkResult r = ik.Solve(p, n, wam.awaiting(), wam.awaiting());
      ASSERT_TRUE(r.q.allFinite());
      if (!r.ok()) continue;
      ++ok;
      iterations.push_back(r.iterations);
      ExpectSolved(ik, r, p, n);
    }
    const Percentiles it = Summarise(iterations);
    std::printf("[round trip] %s: %d/%d converged (%.1f %%); iterations median %.0f p99 %.0f max %.0f\n", d.name, ok,
                kTrials, 100.0 * ok / kTrials, it.median, it.p99, it.max);
    EXPECT_GE(ok, d.required * kTrials) << d.name;
  }
}

// The virtual hitting plane x = −1.7: y ∈ {−0.6 … 0.6}, z ∈ {0.9 … 1.2}, normal +x and tilted
// ±30° up/down and sideways, each from the awaiting pose.
TEST(RacketIk, HittingPlaneGridFromAwaitingPose) {
  const models::WamConfig wam;
  const RacketIk ik(wam, RacketIkConfig{});
  const double t = 30.0 * M_PI / 180.0;
  const Vector3d normals[] = {TiltedNormal(0, 0), TiltedNormal(t, 0), TiltedNormal(-t, 0), TiltedNormal(0, t),
                              TiltedNormal(0, -t)};
  int total = 0, ok = 0;
  int by_start[4] = {0, 0, 0, 0};
  double farthest = 0.0;  // ‖q − awaiting‖ of the solutions
  std::vector<double> iterations;
  for (double y = -0.6; y <= 0.6 + 1e-9; y += 0.2) {
    for (double z = 0.9; z <= 1.2 + 1e-9; z += 0.1) {
      for (const Vector3d& n : normals) {
        ++total;
        const Vector3d p(-1.7, y, z);
        const IkResult r = ik.Solve(p, n, wam.awaiting(), wam.awaiting());
        if (r.ok()) {
          ++ok;
          ++by_start[r.start];
          farthest = std::max(farthest, (r.q - wam.awaiting()).norm());
          iterations.push_back(r.iterations);
          ExpectSolved(ik, r, p, n);
        } else {
          std::printf("[grid] failed y=%.1f z=%.1f n=(%.2f %.2f %.2f): %s, %.2g m, %.2g rad\n", y, z, n.x(), n.y(),
                      n.z(), IkStatusName(r.status), r.position_error, r.normal_error);
        }
      }
    }
  }
  const Percentiles it = Summarise(iterations);
  std::printf("[grid] %d/%d solved (from seed/rest %d, twin attracted to rest %d, twin %d); iterations median %.0f "
              "p99 %.0f max %.0f; farthest solution %.2f rad from awaiting\n", ok, total, by_start[0] + by_start[1],
              by_start[2], by_start[3], it.median, it.p99, it.max, farthest);
  EXPECT_EQ(ok, total);
}

// The whole striking region: y ∈ [−0.7, 0.7], z ∈ [0.85, 1.3] on x = −1.7 and the normal
// tilted up/down and sideways by each of {0, ±20°, ±40°}. Not all of these need be reachable
// (high backhand corners with the blade tilted down and turned right fail on joint bounds).
TEST(RacketIk, WholeStrikingRegionFromAwaitingPose) {
  const models::WamConfig wam;
  const RacketIk ik(wam, RacketIkConfig{});
  const double t = 40.0 * M_PI / 180.0;
  int total = 0, ok = 0;
  for (int iy = 0; iy <= 14; ++iy) {
    for (int iz = 0; iz <= 9; ++iz) {
      for (int iu = -2; iu <= 2; ++iu) {
        for (int is = -2; is <= 2; ++is) {
          ++total;
          const Vector3d p(-1.7, -0.7 + 0.1 * iy, 0.85 + 0.05 * iz), n = TiltedNormal(iu * t / 2, is * t / 2);
          const IkResult r = ik.Solve(p, n, wam.awaiting(), wam.awaiting());
          ASSERT_TRUE(r.q.allFinite());
          if (!r.ok()) continue;
          ++ok;
          ExpectSolved(ik, r, p, n);
        }
      }
    }
  }
  std::printf("[region] %d/%d solved (%.2f %%)\n", ok, total, 100.0 * ok / total);
  EXPECT_GE(ok, 0.99 * total);
}

TEST(RacketIk, UnreachableTargetIsRefusedClearly) {
  const models::WamConfig wam;
  const RacketIk ik(wam, RacketIkConfig{});
  // 2 m in front of the shoulder, normal +x: beyond the reach bound, refused without iterating.
  IkResult r = ik.Solve(Vector3d(0.0, 0.0, 1.4), Vector3d::UnitX(), wam.awaiting(), wam.awaiting());
  EXPECT_EQ(r.status, IkStatus::kOutOfReach);
  EXPECT_STREQ(IkStatusName(r.status), "out_of_reach");
  EXPECT_TRUE(r.q.allFinite());
  EXPECT_TRUE(std::isfinite(r.position_error));
  EXPECT_GT(r.position_error, 1.0);
  EXPECT_EQ(r.iterations, 0);
  // Within the reach bound but not reachable with that normal (blade facing the shoulder from
  // right below it, ~1.05 m out): attempted, fails, stays finite and within the bounds.
  r = ik.Solve(Vector3d(-2.0, 0.0, 1.4 - 1.08), Vector3d::UnitZ(), wam.awaiting(), wam.awaiting());
  EXPECT_FALSE(r.ok());
  EXPECT_NE(r.status, IkStatus::kOutOfReach);
  EXPECT_TRUE(r.q.allFinite());
  EXPECT_TRUE(std::isfinite(r.position_error) && std::isfinite(r.normal_error));
  EXPECT_TRUE(((r.q - ik.lower()).array() >= -1e-12).all() && ((ik.upper() - r.q).array() >= -1e-12).all());
  std::printf("[unreachable] in-reach bad normal: %s after %d iterations, %.3g m, %.3g rad\n",
              IkStatusName(r.status), r.iterations, r.position_error, r.normal_error);
  // A zero normal is bad input.
  r = ik.Solve(Vector3d(-1.7, 0.0, 1.0), Vector3d::Zero(), wam.awaiting(), wam.awaiting());
  EXPECT_EQ(r.status, IkStatus::kInvalidTarget);
  EXPECT_TRUE(r.q.allFinite());
}

// J5 q̇ = [v; 0]: the blade centre moves with v and the normal does not turn, checked against a
// central difference of FK along q̇.
TEST(RacketIk, JointVelocityReproducesBladeVelocity) {
  const models::WamConfig wam;
  const RacketIk ik(wam, RacketIkConfig{});
  std::mt19937_64 rng(11);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  const double t = 30.0 * M_PI / 180.0;
  int checked = 0;
  for (int trial = 0; trial < 50; ++trial) {
    const Vector3d p(-1.7, 0.6 * u(rng), 1.05 + 0.15 * u(rng));
    const Vector3d n = TiltedNormal(t * u(rng), t * u(rng));
    const IkResult r = ik.Solve(p, n, wam.awaiting(), wam.awaiting());
    if (!r.ok()) continue;
    ++checked;
    const Vector3d v = Vector3d(3.0, 0.0, 1.0) + Vector3d(u(rng), u(rng), u(rng));  // a stroke [m/s]
    Vector3d p_sol, n_sol;  // n(q), within normal_tolerance of n: the axis that may turn
    ik.RacketPose(r.q, &p_sol, &n_sol);
    const JointVector qd = ik.JointVelocity(r.q, n_sol, v);
    ASSERT_TRUE(qd.allFinite());
    const double h = 1e-6;
    Vector3d p1, n1, p0, n0;
    ik.RacketPose(r.q + h * qd, &p1, &n1);
    ik.RacketPose(r.q - h * qd, &p0, &n0);
    const Vector3d v_fd = (p1 - p0) / (2 * h), n_rate = (n1 - n0) / (2 * h);
    EXPECT_LT((v_fd - v).norm(), 1e-6 * v.norm()) << "trial " << trial;
    EXPECT_LT(n_rate.norm(), 1e-6 * v.norm()) << "trial " << trial;  // [1/s]; dn/dt ⟂ n always
  }
  EXPECT_GE(checked, 45);
}

TEST(RacketIk, SolveIsAllocationFree) {
  const models::WamConfig wam;
  const RacketIk ik(wam, RacketIkConfig{});
  const Vector3d p(-1.7, 0.3, 1.1), n = TiltedNormal(0.3, -0.2);
  const long before = ttbot::test_support::Allocations();
  const IkResult r = ik.Solve(p, n, wam.awaiting(), wam.awaiting());
  const IkResult r2 = ik.Solve(Vector3d(0, 0, 0), n, wam.awaiting(), wam.awaiting());  // refused path
  const IkResult r3 = ik.Solve(Vector3d(-2.0, 0.0, 0.32), Vector3d::UnitZ(), wam.awaiting(), wam.awaiting());
  const JointVector qd = ik.JointVelocity(r.q, n, Vector3d(3, 0, 1));
  EXPECT_EQ(ttbot::test_support::Allocations() - before, 0);
  EXPECT_TRUE(r.ok());
  EXPECT_FALSE(r2.ok());
  EXPECT_FALSE(r3.ok());
  EXPECT_TRUE(qd.allFinite());
}

// Timing for the record (the replan budget is < 1 ms): hitting-plane targets from the awaiting
// pose (cold) and a replan warm-started from the solution of a target 1–2 cm / 1–2° away.
TEST(RacketIk, SolveTiming) {
  const models::WamConfig wam;
  const RacketIk ik(wam, RacketIkConfig{});
  std::mt19937_64 rng(3);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  const double t = 30.0 * M_PI / 180.0;
  std::vector<double> cold, warm, warm_iterations;
  int warm_ok = 0, warm_total = 0;
  for (int trial = 0; trial < 2000; ++trial) {
    const Vector3d p(-1.7, 0.6 * u(rng), 1.05 + 0.15 * u(rng));
    const double up = t * u(rng), side = t * u(rng);
    auto t0 = std::chrono::steady_clock::now();
    const IkResult r = ik.Solve(p, TiltedNormal(up, side), wam.awaiting(), wam.awaiting());
    auto t1 = std::chrono::steady_clock::now();
    cold.push_back(std::chrono::duration<double, std::micro>(t1 - t0).count());
    if (!r.ok()) continue;
    const Vector3d p2 = p + 0.015 * Vector3d(u(rng), u(rng), u(rng));
    const Vector3d n2 = TiltedNormal(up + 0.02 * u(rng), side + 0.02 * u(rng));
    t0 = std::chrono::steady_clock::now();
    const IkResult r2 = ik.Solve(p2, n2, r.q, wam.awaiting());
    t1 = std::chrono::steady_clock::now();
    warm.push_back(std::chrono::duration<double, std::micro>(t1 - t0).count());
    ++warm_total;
    if (r2.ok()) ++warm_ok, warm_iterations.push_back(r2.iterations);
  }
  const Percentiles c = Summarise(cold), w = Summarise(warm), wi = Summarise(warm_iterations);
  std::printf("[timing] cold (from awaiting): median %.1f us, p99 %.1f us, max %.1f us\n", c.median, c.p99, c.max);
  std::printf("[timing] warm (replan): median %.1f us, p99 %.1f us, max %.1f us; %d/%d ok, iterations median %.0f "
              "max %.0f\n", w.median, w.p99, w.max, warm_ok, warm_total, wi.median, wi.max);
  EXPECT_EQ(warm_ok, warm_total);
  EXPECT_LT(w.median, 1000.0);  // generous: shared CI machines; the printed numbers are the record
}

}  // namespace
}  // namespace ttbot::kinematics
