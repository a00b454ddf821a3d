// BallFilter on flights of the truth simulator (world::BallSimulator, with spin, so Magnus is
// real model error) seen through Gaussian position noise σ = 2 mm at 200 Hz: velocity error
// after 50 ms, gating of an injected outlier, the table bounce, a new flight, the polyfit
// estimator, Jacobians against finite differences, and allocation-free Update / Predict.
#include "perception/ball_filter.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <vector>

#include "common/random.h"
#include "support/allocation_counter.h"
#include "world/ball_simulator.h"

namespace ttbot::perception {
namespace {

constexpr double kFrame = 0.005;  // 200 Hz
constexpr double kSigma = 0.002;

struct Frame {
  double t;
  world::BallState truth;
  Eigen::Vector3d z;
};

struct Flight {
  std::vector<Frame> frames;
  double bounce_t = -1;  // first table contact
};

// A serve from the opponent's end towards the robot, bouncing once on the robot's half.
Flight Simulate(uint64_t seed, const Eigen::Vector3d& p0, const Eigen::Vector3d& v0,
                const Eigen::Vector3d& w0, double duration, double t0 = 0.0) {
  world::TableConfig table;
  world::BallSimulator sim(table, world::RacketGeometry{});
  world::BallState s;
  s.pos = p0;
  s.vel = v0;
  s.spin = w0;
  sim.Reset(s);
  common::Rng rng(seed);
  Flight f;
  const int sub = 5;  // 1 ms truth steps
  for (int k = 0; k * kFrame <= duration + 1e-12; ++k) {
    if (k > 0) {
      for (int i = 0; i < sub; ++i) {
        world::ContactEvent ev[4];
        const int n = sim.Step(kFrame / sub, nullptr, 0, ev, 4);
        for (int e = 0; e < n; ++e)
          if (ev[e].kind == world::ContactEvent::kTable && f.bounce_t < 0)
            f.bounce_t = t0 + (k - 1) * kFrame + i * kFrame / sub + ev[e].time_in_step;
      }
    }
    Frame fr;
    fr.t = t0 + k * kFrame;
    fr.truth = sim.state();
    fr.z = fr.truth.pos + Eigen::Vector3d(rng.Normal(0, kSigma), rng.Normal(0, kSigma), rng.Normal(0, kSigma));
    f.frames.push_back(fr);
  }
  return f;
}

const Eigen::Vector3d kP0(1.3, 0.1, 0.95);
const Eigen::Vector3d kV0(-6.0, -0.2, 1.5);

double Rms(const std::vector<double>& e) {
  double s = 0;
  for (double x : e) s += x * x;
  return e.empty() ? 0.0 : std::sqrt(s / e.size());
}

TEST(BallFilterTest, VelocityErrorAfter50msOfFlight) {
  BallFilterConfig cfg;
  for (const Eigen::Vector3d& spin : {Eigen::Vector3d(0, 0, 0), Eigen::Vector3d(0, -40, 0),
                                      Eigen::Vector3d(0, 40, 20)}) {
    std::vector<double> at50, after50, pos_after50;
    int64_t rejected = 0;
    for (uint64_t seed = 1; seed <= 20; ++seed) {
      const Flight f = Simulate(seed, kP0, kV0, spin, 0.55);
      ASSERT_GT(f.bounce_t, 0.3);
      BallFilter filter(cfg);
      for (const Frame& fr : f.frames) {
        filter.Update(fr.t, fr.z);
        if (fr.t < 0.05 - 1e-9 || fr.t >= f.bounce_t) continue;
        ASSERT_EQ(filter.status(), BallFilter::Status::kTracking);
        const double ev = (filter.estimate().vel - fr.truth.vel).norm();
        if (std::abs(fr.t - 0.05) < 1e-9) at50.push_back(ev);
        after50.push_back(ev);
        pos_after50.push_back((filter.estimate().pos - fr.truth.pos).norm());
      }
      rejected += filter.rejected();
    }
    std::printf("spin (%g, %g, %g): |v err| RMS at 50 ms %.4f m/s, over [50 ms, bounce) %.4f m/s, "
                "|p err| RMS %.2f mm, rejected %lld of %zu\n", spin.x(), spin.y(), spin.z(), Rms(at50),
                Rms(after50), 1e3 * Rms(pos_after50), static_cast<long long>(rejected), after50.size());
    // The gate is χ²(3) at 0.999: a few of these noise points fall outside it by chance.
    EXPECT_LE(rejected, 0.005 * after50.size());
    EXPECT_LE(Rms(at50), 0.1);
    EXPECT_LE(Rms(after50), 0.1);
  }
}

TEST(BallFilterTest, GatingRejectsAnOutlierAndTheTrackContinues) {
  const Flight f = Simulate(7, kP0, kV0, Eigen::Vector3d(0, -40, 0), 0.2);
  BallFilter filter(BallFilterConfig{});
  std::vector<double> after;
  for (size_t k = 0; k < f.frames.size(); ++k) {
    Eigen::Vector3d z = f.frames[k].z;
    if (k == 20) z.y() += 0.3;
    const BallFilter::Outcome o = filter.Update(f.frames[k].t, z);
    if (k == 20) {
      EXPECT_EQ(o, BallFilter::Outcome::kRejected);
    } else if (k >= BallFilterConfig{}.init_points) {
      EXPECT_EQ(o, BallFilter::Outcome::kAccepted) << k;
    }
    if (k > 20) after.push_back((filter.estimate().vel - f.frames[k].truth.vel).norm());
  }
  EXPECT_EQ(filter.rejected(), 1);
  EXPECT_EQ(filter.status(), BallFilter::Status::kTracking);
  std::printf("after the outlier: |v err| RMS %.4f m/s\n", Rms(after));
  EXPECT_LE(Rms(after), 0.1);
}

TEST(BallFilterTest, BounceIsHandled) {
  for (const Eigen::Vector3d& spin : {Eigen::Vector3d(0, 0, 0), Eigen::Vector3d(0, -40, 0),
                                      Eigen::Vector3d(0, 40, 20)}) {
    std::vector<double> v_all, v_late, p_all;
    int64_t rejected = 0;
    for (uint64_t seed = 1; seed <= 20; ++seed) {
      const Flight f = Simulate(seed, kP0, kV0, spin, 0.55);
      BallFilter filter(BallFilterConfig{});
      for (const Frame& fr : f.frames) {
        filter.Update(fr.t, fr.z);
        if (fr.t <= f.bounce_t) continue;
        ASSERT_EQ(filter.status(), BallFilter::Status::kTracking);
        const double ev = (filter.estimate().vel - fr.truth.vel).norm();
        v_all.push_back(ev);
        if (fr.t > f.bounce_t + 0.05) v_late.push_back(ev);
        p_all.push_back((filter.estimate().pos - fr.truth.pos).norm());
      }
      EXPECT_EQ(filter.bounces(), 1) << seed;
      EXPECT_EQ(filter.new_flights(), 0) << seed;
      rejected += filter.rejected();
    }
    std::printf("spin (%g, %g, %g) after the bounce: |v err| RMS %.4f m/s (after +50 ms %.4f), "
                "|p err| RMS %.2f mm, rejected %lld of %zu\n", spin.x(), spin.y(), spin.z(), Rms(v_all),
                Rms(v_late), 1e3 * Rms(p_all), static_cast<long long>(rejected), v_all.size());
    EXPECT_LE(Rms(v_all), 0.3);
    EXPECT_LE(Rms(v_late), 0.1);
    EXPECT_LE(Rms(p_all), 0.004);
  }
}

TEST(BallFilterTest, FarPointsStartANewFlight) {
  const Flight a = Simulate(3, kP0, kV0, Eigen::Vector3d::Zero(), 0.15);
  // A second ball, thrown the other way, starting right after.
  const double t1 = a.frames.back().t + kFrame;
  const Flight b = Simulate(4, Eigen::Vector3d(-1.0, 0.3, 1.1), Eigen::Vector3d(4.0, 0.0, 1.0),
                            Eigen::Vector3d::Zero(), 0.15, t1);
  BallFilterConfig cfg;
  BallFilter filter(cfg);
  for (const Frame& fr : a.frames) filter.Update(fr.t, fr.z);
  int k = 0;
  for (const Frame& fr : b.frames) {
    const BallFilter::Outcome o = filter.Update(fr.t, fr.z);
    ++k;
    if (k < cfg.reinit_frames) EXPECT_EQ(o, BallFilter::Outcome::kRejected) << k;
    if (k == cfg.reinit_frames) EXPECT_EQ(o, BallFilter::Outcome::kNewFlight);
  }
  EXPECT_EQ(filter.new_flights(), 1);
  EXPECT_EQ(filter.status(), BallFilter::Status::kTracking);
  EXPECT_LT((filter.estimate().vel - b.frames.back().truth.vel).norm(), 0.1);

  filter.Reset(b.frames.back().t);
  EXPECT_EQ(filter.status(), BallFilter::Status::kEmpty);
  BallEstimate e;
  EXPECT_FALSE(filter.Predict(1.0, &e));
  EXPECT_EQ(filter.Update(b.frames.back().t - 0.01, b.frames.back().z), BallFilter::Outcome::kIgnored);
}

TEST(BallFilterTest, PolyfitEstimator) {
  BallFilterConfig cfg;
  cfg.estimator = "polyfit";
  std::vector<double> before, after;
  for (uint64_t seed = 1; seed <= 20; ++seed) {
    const Flight f = Simulate(seed, kP0, kV0, Eigen::Vector3d(0, -40, 0), 0.55);
    BallFilter filter(cfg);
    for (const Frame& fr : f.frames) {
      filter.Update(fr.t, fr.z);
      const double ev = (filter.estimate().vel - fr.truth.vel).norm();
      if (fr.t >= 0.05 && fr.t < f.bounce_t) before.push_back(ev);
      if (fr.t > f.bounce_t + 0.05) after.push_back(ev);
    }
    EXPECT_EQ(filter.bounces(), 1);
  }
  std::printf("polyfit: |v err| RMS over [50 ms, bounce) %.4f m/s, after bounce + 50 ms %.4f m/s\n",
              Rms(before), Rms(after));
  // A quadratic fit's end-point velocity over a 45 ms window of 2 mm points has σ ≈ 0.15 m/s per
  // axis: the paper's estimator is several times noisier than the filter.
  EXPECT_LE(Rms(before), 0.35);
  EXPECT_LE(Rms(after), 0.35);
}

TEST(BallFilterTest, JacobiansMatchFiniteDifferences) {
  world::BallCoefficients c;
  BallFilter::Vec6 x;
  x << 0.3, -0.1, 1.0, -6.0, 0.4, -1.5;
  BallFilter::Mat6 F;
  BallFilter::StepRk4(c, x, 0.004, &F);
  for (int j = 0; j < 6; ++j) {
    const double h = 1e-6;
    BallFilter::Vec6 xp = x, xm = x;
    xp(j) += h;
    xm(j) -= h;
    const BallFilter::Vec6 d =
        (BallFilter::StepRk4(c, xp, 0.004, nullptr) - BallFilter::StepRk4(c, xm, 0.004, nullptr)) / (2 * h);
    EXPECT_LT((d - F.col(j)).norm(), 1e-8) << j;
  }
  // Rolling (slow slip) and sliding (fast slip) rebounds.
  for (const Eigen::Vector3d& v : {Eigen::Vector3d(0.5, 0.2, -3.0), Eigen::Vector3d(-6.0, 0.4, -2.0)}) {
    Eigen::Matrix3d J;
    BallFilter::Rebound(c, v, &J);
    for (int j = 0; j < 3; ++j) {
      const double h = 1e-6;
      Eigen::Vector3d vp = v, vm = v;
      vp(j) += h;
      vm(j) -= h;
      const Eigen::Vector3d d = (BallFilter::Rebound(c, vp, nullptr) - BallFilter::Rebound(c, vm, nullptr)) / (2 * h);
      EXPECT_LT((d - J.col(j)).norm(), 1e-7) << v.transpose() << " " << j;
    }
  }
}

TEST(BallFilterTest, UpdateAndPredictAllocateNothing) {
  const Flight f = Simulate(5, kP0, kV0, Eigen::Vector3d(0, -40, 0), 0.55);
  for (const char* est : {"ekf", "polyfit"}) {
    BallFilterConfig cfg;
    cfg.estimator = est;
    BallFilter filter(cfg);
    BallEstimate e;
    std::vector<double> us;
    us.reserve(f.frames.size());
    const long before = test_support::Allocations();
    for (size_t k = 0; k < f.frames.size(); ++k) {
      const auto t0 = std::chrono::steady_clock::now();
      filter.Update(f.frames[k].t, f.frames[k].z);
      const auto t1 = std::chrono::steady_clock::now();
      us.push_back(std::chrono::duration<double, std::micro>(t1 - t0).count());
      filter.Predict(f.frames[k].t + 0.3, &e);
    }
    filter.Update(f.frames.back().t + 1.0, f.frames.back().z);  // lost → new init
    filter.Reset(10.0);
    EXPECT_EQ(test_support::Allocations(), before) << est;
    // Timing of tracking updates (after the init), several passes over the flight.
    std::vector<double> track;
    for (int pass = 0; pass < 50; ++pass) {
      BallFilter g(cfg);
      for (size_t k = 0; k < f.frames.size(); ++k) {
        const auto t0 = std::chrono::steady_clock::now();
        g.Update(f.frames[k].t, f.frames[k].z);
        const auto t1 = std::chrono::steady_clock::now();
        if (k >= static_cast<size_t>(cfg.init_points)) track.push_back(std::chrono::duration<double, std::micro>(t1 - t0).count());
      }
    }
    std::sort(track.begin(), track.end());
    std::printf("%s Update: median %.2f us, p99 %.2f us (n = %zu)\n", est, track[track.size() / 2],
                track[track.size() * 99 / 100], track.size());
  }
}

}  // namespace
}  // namespace ttbot::perception
