// BallFilter on flights of the truth simulator (sim::BallSimulator, with spin: model error
// for the 6-state filter, estimated by the 9-state one) seen through Gaussian position noise
// σ = 2 mm at 200 Hz: velocity error after 50 ms, gating of an injected outlier, the table
// bounce, a new flight, the polyfit estimator, Jacobians against finite differences, and
// allocation-free Update / Predict — each for estimate_spin false (the filter as before) and
// true. Then launcher serves (per-serve coefficients, spin 20–60 rad/s and a heavy-spin set):
// velocity RMS after 50 ms of each flight segment and the hitting-point error of
// prediction::FlightPredictor fed from the filter, spin vs spin-free.
#include "perception/ball_filter.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <vector>

#include <memory>

#include "common/random.h"
#include "models/ball_contact.h"
#include "models/ball_flight.h"
#include "prediction/flight_predictor.h"
#include "sim/world/ball_simulator.h"
#include "sim/world/launcher.h"
#include "support/allocation_counter.h"

namespace ttbot::perception {
namespace {

constexpr double kFrame = 0.005;  // 200 Hz
constexpr double kSigma = 0.002;

struct Frame {
  double t;
  models::BallState truth;
  Eigen::Vector3d z;
};

struct Flight {
  std::vector<Frame> frames;
  double bounce_t = -1;  // first table contact
};

// A serve from the opponent's end towards the robot, bouncing once on the robot's half.
Flight Simulate(uint64_t seed, const Eigen::Vector3d& p0, const Eigen::Vector3d& v0,
                const Eigen::Vector3d& w0, double duration, double t0 = 0.0) {
  models::TableConfig table;
  sim::BallSimulator sim(table, models::RacketGeometry{});
  models::BallState s;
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
        sim::ContactEvent ev[4];
        const int n = sim.Step(kFrame / sub, nullptr, 0, ev, 4);
        for (int e = 0; e < n; ++e)
          if (ev[e].kind == sim::ContactEvent::kTable && f.bounce_t < 0)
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

// The tests that ran on the 6-state filter run on both: GetParam() = estimate_spin.
class BallFilterTest : public ::testing::TestWithParam<bool> {
 protected:
  BallFilterConfig Config() const {
    BallFilterConfig c;
    c.estimate_spin = GetParam();
    return c;
  }
};
INSTANTIATE_TEST_SUITE_P(Spin, BallFilterTest, ::testing::Bool(),
                         [](const ::testing::TestParamInfo<bool>& i) { return i.param ? "spin" : "nospin"; });

TEST_P(BallFilterTest, VelocityErrorAfter50msOfFlight) {
  BallFilterConfig cfg = Config();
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
    std::printf("%s spin (%g, %g, %g): |v err| RMS at 50 ms %.4f m/s, over [50 ms, bounce) %.4f m/s, "
                "|p err| RMS %.2f mm, rejected %lld of %zu\n", GetParam() ? "9-state" : "6-state", spin.x(), spin.y(), spin.z(), Rms(at50),
                Rms(after50), 1e3 * Rms(pos_after50), static_cast<long long>(rejected), after50.size());
    // The gate is χ²(3) at 0.999: a few of these noise points fall outside it by chance.
    EXPECT_LE(rejected, 0.005 * after50.size());
    EXPECT_LE(Rms(at50), 0.1);
    EXPECT_LE(Rms(after50), 0.1);
  }
}

TEST_P(BallFilterTest, GatingRejectsAnOutlierAndTheTrackContinues) {
  const Flight f = Simulate(7, kP0, kV0, Eigen::Vector3d(0, -40, 0), 0.2);
  BallFilter filter(Config());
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
  std::printf("%s after the outlier: |v err| RMS %.4f m/s\n", GetParam() ? "9-state" : "6-state", Rms(after));
  EXPECT_LE(Rms(after), 0.1);
}

TEST_P(BallFilterTest, BounceIsHandled) {
  for (const Eigen::Vector3d& spin : {Eigen::Vector3d(0, 0, 0), Eigen::Vector3d(0, -40, 0),
                                      Eigen::Vector3d(0, 40, 20)}) {
    std::vector<double> v_all, v_late, p_all;
    int64_t rejected = 0;
    for (uint64_t seed = 1; seed <= 20; ++seed) {
      const Flight f = Simulate(seed, kP0, kV0, spin, 0.55);
      BallFilter filter(Config());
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
    std::printf("%s spin (%g, %g, %g) after the bounce: |v err| RMS %.4f m/s (after +50 ms %.4f), "
                "|p err| RMS %.2f mm, rejected %lld of %zu\n", GetParam() ? "9-state" : "6-state", spin.x(), spin.y(), spin.z(), Rms(v_all),
                Rms(v_late), 1e3 * Rms(p_all), static_cast<long long>(rejected), v_all.size());
    EXPECT_LE(Rms(v_all), 0.3);
    EXPECT_LE(Rms(v_late), 0.1);
    EXPECT_LE(Rms(p_all), 0.004);
  }
}

TEST_P(BallFilterTest, FarPointsStartANewFlight) {
  const Flight a = Simulate(3, kP0, kV0, Eigen::Vector3d::Zero(), 0.15);
  // A second ball, thrown the other way, starting right after.
  const double t1 = a.frames.back().t + kFrame;
  const Flight b = Simulate(4, Eigen::Vector3d(-1.0, 0.3, 1.1), Eigen::Vector3d(4.0, 0.0, 1.0),
                            Eigen::Vector3d::Zero(), 0.15, t1);
  BallFilterConfig cfg = Config();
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

TEST_P(BallFilterTest, PolyfitEstimator) {
  BallFilterConfig cfg = Config();  // polyfit is always the 6-state model
  cfg.estimator = BallEstimator::kPolyfit;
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

TEST(BallFilterModelTest, JacobiansMatchFiniteDifferences) {
  models::BallCoefficients c;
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

TEST(BallFilterModelTest, SpinJacobiansMatchFiniteDifferences) {
  models::BallCoefficients c;
  BallFilter::Vec9 x;
  x << 0.3, -0.1, 1.0, -6.0, 0.4, -1.5, 10.0, -45.0, 20.0;
  BallFilter::Mat9 F;
  const BallFilter::Vec9 x1 = BallFilter::StepRk4Spin(c, x, 0.004, &F);
  // The step is models::FlightStepRk4 (same Magnus convention).
  models::BallState s;
  s.pos = x.head<3>();
  s.vel = x.segment<3>(3);
  s.spin = x.tail<3>();
  models::FlightStepRk4(c, 0.004, &s);
  EXPECT_LT((x1.head<3>() - s.pos).norm(), 1e-15);
  EXPECT_LT((x1.segment<3>(3) - s.vel).norm(), 1e-13);
  EXPECT_EQ(x1.tail<3>(), s.spin);
  for (int j = 0; j < 9; ++j) {
    const double h = j < 6 ? 1e-6 : 1e-4;
    BallFilter::Vec9 xp = x, xm = x;
    xp(j) += h;
    xm(j) -= h;
    const BallFilter::Vec9 d = (BallFilter::StepRk4Spin(c, xp, 0.004, nullptr) -
                                BallFilter::StepRk4Spin(c, xm, 0.004, nullptr)) / (2 * h);
    EXPECT_LT((d - F.col(j)).norm(), 1e-8) << j;
  }
  // With k_M = 0 and ω = 0 the 9-state step is the 6-state one.
  models::BallCoefficients c0 = c;
  c0.k_magnus = 0;
  BallFilter::Vec9 x0 = x;
  x0.tail<3>().setZero();
  BallFilter::Mat6 F6;
  const BallFilter::Vec6 y6 = BallFilter::StepRk4(c0, x0.head<6>(), 0.004, &F6);
  const BallFilter::Vec9 y9 = BallFilter::StepRk4Spin(c0, x0, 0.004, &F);
  EXPECT_LT((y9.head<6>() - y6).norm(), 1e-15);
  EXPECT_LT((F.topLeftCorner<6, 6>() - F6).norm(), 1e-15);
  // Rebounds with spin: rolling (slow slip), sliding (fast slip, and topspin / backspin that
  // change the slip), against ApplyBallContact and finite differences.
  struct Case { Eigen::Vector3d v, w; bool sliding; };
  for (const Case& k : {Case{{0.5, 0.2, -3.0}, {5.0, -10.0, 3.0}, false},
                        Case{{-6.0, 0.4, -2.0}, {0.0, -40.0, 0.0}, true},
                        Case{{-6.0, 0.4, -2.0}, {20.0, 60.0, -10.0}, true},
                        Case{{-3.0, 1.0, -2.5}, {-30.0, 100.0, 0.0}, true},
                        Case{{-1.0, 0.2, -3.0}, {5.0, -40.0, 0.0}, false},
                        Case{{-1.0, 0.0, -3.0}, {0.0, 0.0, 0.0}, false}}) {
    BallFilter::Vec6 vw, out;
    vw << k.v, k.w;
    BallFilter::Mat6 J;
    BallFilter::ReboundSpin(c, vw, &out, &J);
    models::ContactSurface table;
    table.restitution = c.table_restitution;
    table.friction = c.table_friction;
    models::BallState b;
    b.vel = k.v;
    b.spin = k.w;
    const models::ContactResult r = models::ApplyBallContact(table, c.mass, c.radius, &b);
    EXPECT_EQ(r.sliding, k.sliding) << vw.transpose();
    EXPECT_EQ(out.head<3>(), b.vel);
    EXPECT_EQ(out.tail<3>(), b.spin);
    for (int j = 0; j < 6; ++j) {
      const double h = j < 3 ? 1e-6 : 1e-4;
      BallFilter::Vec6 p = vw, m = vw, op, om;
      p(j) += h;
      m(j) -= h;
      BallFilter::ReboundSpin(c, p, &op, nullptr);
      BallFilter::ReboundSpin(c, m, &om, nullptr);
      EXPECT_LT(((op - om) / (2 * h) - J.col(j)).norm(), 1e-6 * (1 + J.col(j).norm())) << vw.transpose() << " " << j;
    }
    if (k.w.isZero()) {
      Eigen::Matrix3d Jv;
      EXPECT_LT((BallFilter::Rebound(c, k.v, &Jv) - out.head<3>()).norm(), 1e-15);
      EXPECT_LT((J.topLeftCorner<3, 3>() - Jv).norm(), 1e-15);
    }
  }
}

// --- launcher serves: spin vs spin-free filter, velocity and hitting-point errors ------------

constexpr double kPlaneX = -1.6;

struct Serve {
  std::vector<Frame> frames;          // 200 Hz, from the serve until just past the plane
  std::vector<double> segment_start;  // per frame: serve or latest table bounce
  std::vector<double> bounces;        // truth table contacts
  bool crossed = false;
  double cross_t = 0;
  Eigen::Vector3d cross_p;
};

Serve SimulateServe(const sim::Serve& sv, uint64_t noise_seed) {
  sim::BallSimulator sim(models::TableConfig{}, models::RacketGeometry{});
  sim.SetCoefficients(sv.coefficients);
  sim.Reset(sv.state);
  common::Rng rng(noise_seed);
  Serve s;
  double seg = 0;
  const int sub = 5;  // 1 ms truth steps
  for (int k = 0; k < 400; ++k) {
    if (k > 0) {
      for (int i = 0; i < sub; ++i) {
        const Eigen::Vector3d p0 = sim.state().pos;
        sim::ContactEvent ev[4];
        const int n = sim.Step(kFrame / sub, nullptr, 0, ev, 4);
        for (int e = 0; e < n; ++e) {
          if (ev[e].kind != sim::ContactEvent::kTable) return Serve{};  // net / floor: not a serve to use
          seg = (k - 1) * kFrame + i * kFrame / sub + ev[e].time_in_step;
          s.bounces.push_back(seg);
        }
        const Eigen::Vector3d p1 = sim.state().pos;
        if (!s.crossed && p0.x() > kPlaneX && p1.x() <= kPlaneX) {
          const double a = (p0.x() - kPlaneX) / (p0.x() - p1.x());
          s.crossed = true;
          s.cross_t = (k - 1) * kFrame + (i + a) * kFrame / sub;
          s.cross_p = p0 + a * (p1 - p0);
        }
      }
    }
    Frame fr;
    fr.t = k * kFrame;
    fr.truth = sim.state();
    fr.z = fr.truth.pos + Eigen::Vector3d(rng.Normal(0, kSigma), rng.Normal(0, kSigma), rng.Normal(0, kSigma));
    s.frames.push_back(fr);
    s.segment_start.push_back(seg);
    if (s.crossed && fr.t > s.cross_t + 0.02) break;
  }
  return s;
}

// A frame within kBounceAmbiguity before a true bounce: the filter, unbiased in z to ~1 mm
// (0.4 ms at 2.5 m/s), may already have bounced (a ~5 m/s velocity "error" of timing alone).
constexpr double kBounceAmbiguity = 0.002;
bool NearBounce(const Serve& s, double t) {
  for (double b : s.bounces)
    if (t < b && t > b - kBounceAmbiguity) return true;
  return false;
}

struct ServeFigures {
  std::vector<double> dv;                       // |v err| ≥ 50 ms into a segment, before the plane,
                                                // not within kBounceAmbiguity before a bounce
  std::vector<double> dv_all;                   // the same with those frames
  std::vector<double> dw;                       // |ω err| of the same states (spin filter)
  std::array<std::vector<double>, 21> hit;      // hitting-point error [m] per 25 ms bin of time to hit
};

// Runs `cfg` (nullptr: the truth state itself, with or without spin per `truth_spin`) on the serves.
void Evaluate(const std::vector<Serve>& serves, const BallFilterConfig* cfg, bool truth_spin, ServeFigures* out) {
  const prediction::FlightPredictor predictor{prediction::PredictionConfig{}};
  auto pred = std::make_unique<prediction::FlightPrediction>();
  for (const Serve& s : serves) {
    std::unique_ptr<BallFilter> filter;
    if (cfg) filter = std::make_unique<BallFilter>(*cfg);
    for (size_t k = 0; k < s.frames.size(); ++k) {
      const Frame& fr = s.frames[k];
      prediction::BallSample b;
      b.t = fr.t;
      if (filter) {
        filter->Update(fr.t, fr.z);
        if (filter->status() != BallFilter::Status::kTracking) continue;
        b.pos = filter->estimate().pos;
        b.vel = filter->estimate().vel;
        b.spin = filter->estimate().spin;
      } else {
        b.pos = fr.truth.pos;
        b.vel = fr.truth.vel;
        if (truth_spin) b.spin = fr.truth.spin;
      }
      if (fr.t >= s.cross_t) continue;
      if (fr.t - s.segment_start[k] >= 0.05 - 1e-9) {
        out->dv_all.push_back((b.vel - fr.truth.vel).norm());
        if (!NearBounce(s, fr.t)) {
          out->dv.push_back((b.vel - fr.truth.vel).norm());
          out->dw.push_back((b.spin - fr.truth.spin).norm());
        }
      }
      const double tt = s.cross_t - fr.t;
      const int bin = static_cast<int>(std::lround(tt / 0.025));
      if (bin >= static_cast<int>(out->hit.size())) continue;
      predictor.Predict(b, pred.get());
      if (!pred->crossed_plane) continue;
      out->hit[bin].push_back((pred->crossing.pos - s.cross_p).norm());
    }
  }
}

double Mean(const std::vector<double>& e) {
  double s = 0;
  for (double x : e) s += x;
  return e.empty() ? NAN : s / e.size();
}

std::vector<Serve> LauncherServes(const sim::LauncherConfig& lc, uint64_t seed, int n) {
  sim::BallLauncher launcher(lc, seed);
  std::vector<Serve> out;
  for (int i = 0; i < n; ++i) {
    const sim::Serve sv = launcher.NextServe();
    Serve s = SimulateServe(sv, 1000 + i);
    if (s.crossed) out.push_back(std::move(s));
  }
  return out;
}

void ReportServes(const char* title, const std::vector<Serve>& serves, ServeFigures* spin, ServeFigures* nospin) {
  BallFilterConfig with, without;
  with.estimate_spin = true;
  without.estimate_spin = false;
  ServeFigures truth_v, truth_vw;
  Evaluate(serves, &with, false, spin);
  Evaluate(serves, &without, false, nospin);
  Evaluate(serves, nullptr, false, &truth_v);
  Evaluate(serves, nullptr, true, &truth_vw);
  std::printf("%s (%zu serves): |v err| RMS >= 50 ms into each segment: spin filter %.4f m/s, spin-free %.4f m/s "
              "(with the frames < %.0f ms before a bounce: %.4f, %.4f); |w err| RMS (spin filter) %.1f rad/s\n",
              title, serves.size(), Rms(spin->dv), Rms(nospin->dv), 1e3 * kBounceAmbiguity, Rms(spin->dv_all),
              Rms(nospin->dv_all), Rms(spin->dw));
  std::printf("  hitting-point error [cm] vs time to the hit (mean): spin filter | spin-free filter | truth (p, v) | truth (p, v, w)\n");
  for (size_t b = 0; b < spin->hit.size(); b += 2)
    std::printf("    %3zu ms  %6.2f | %6.2f | %6.2f | %6.2f\n", b * 25, 100 * Mean(spin->hit[b]), 100 * Mean(nospin->hit[b]),
                100 * Mean(truth_v.hit[b]), 100 * Mean(truth_vw.hit[b]));
  std::printf("    150 ms  %6.2f | %6.2f | %6.2f | %6.2f\n", 100 * Mean(spin->hit[6]), 100 * Mean(nospin->hit[6]),
              100 * Mean(truth_v.hit[6]), 100 * Mean(truth_vw.hit[6]));
}

TEST(BallFilterServesTest, SpinFilterOnLauncherServes) {
  const std::vector<Serve> serves = LauncherServes(sim::LauncherConfig{}, 7, 60);
  ASSERT_GE(serves.size(), 50u);
  ServeFigures spin, nospin;
  ReportServes("launcher defaults", serves, &spin, &nospin);
  EXPECT_LE(Rms(spin.dv), 0.1);
  EXPECT_LT(Rms(spin.dv), Rms(nospin.dv));
  EXPECT_LE(Mean(spin.hit[6]), 0.02);  // 150 ms before the hit
  EXPECT_LT(Mean(spin.hit[6]), Mean(nospin.hit[6]));
}

TEST(BallFilterServesTest, SpinFilterOnHeavySpinServes) {
  // 60–180 rad/s about axes up to 45° off topspin (the launcher's heavy end; not the default).
  sim::LauncherConfig lc;
  lc.spin_mean = 120.0;
  lc.spin_spread = 60.0;
  lc.spin_axis_spread_deg = 45.0;
  const std::vector<Serve> serves = LauncherServes(lc, 11, 60);
  ASSERT_GE(serves.size(), 30u);
  ServeFigures spin, nospin;
  ReportServes("heavy spin", serves, &spin, &nospin);
  EXPECT_LE(Rms(spin.dv), 0.1);
  EXPECT_LT(Rms(spin.dv), Rms(nospin.dv));
  EXPECT_LE(Mean(spin.hit[6]), 0.02);
}

TEST_P(BallFilterTest, UpdateAndPredictAllocateNothing) {
  const Flight f = Simulate(5, kP0, kV0, Eigen::Vector3d(0, -40, 0), 0.55);
  for (const BallEstimator est : {BallEstimator::kEkf, BallEstimator::kPolyfit}) {
    BallFilterConfig cfg = Config();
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
    EXPECT_EQ(test_support::Allocations(), before) << common::NameOf(est);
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
    std::printf("%s%s Update: median %.2f us, p99 %.2f us (n = %zu)\n", common::NameOf(est),
                cfg.estimate_spin && cfg.estimator == BallEstimator::kEkf ? " (spin)" : "", track[track.size() / 2],
                track[track.size() * 99 / 100], track.size());
  }
}

}  // namespace
}  // namespace ttbot::perception
