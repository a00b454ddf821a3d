// Racket hitting state against the world's own truth physics: the racket it returns, applied by
// models::ApplyBallContact (and by sim::BallSimulator's swept contact with a moving disc) to the
// incoming ball, sends the ball under world flight onto the target over the net. The reference
// flies with a finer step and finds landing and net crossing by its own interpolation.
#include "planning/racket_hitting_state.h"

#include <gtest/gtest.h>

#include "support/allocation_counter.h"

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <new>
#include <vector>

#include "models/ball_contact.h"
#include "models/ball_flight.h"
#include "sim/world/ball_simulator.h"


namespace ttbot::planning {
namespace {

using prediction::StrikingPoint;

constexpr double kLandingTolerance = 0.02;    // [m] the requirement
constexpr double kClearanceSlack = 1e-3;      // [m] below the margin accepted in the reference
constexpr double kReferenceDt = 0.0005;       // [s] finer than the planner's 4 ms

struct Outcome {
  bool landed = false;
  Eigen::Vector2d landing = Eigen::Vector2d::Zero();
  double net_clearance = -1e9;  // ball bottom above the net top where it crosses x = 0
};

// Flies `s` with world flight until the centre comes down to the table top + r; linear
// interpolation inside the (short) reference step.
Outcome FlyReference(const models::BallCoefficients& c, const models::TableConfig& table, models::BallState s) {
  Outcome o;
  const double z_land = table.height + c.radius;
  for (int k = 0; k < 10000; ++k) {
    const models::BallState prev = s;
    models::FlightStepRk4(c, kReferenceDt, &s);
    if (prev.pos.x() < 0.0 && s.pos.x() >= 0.0) {
      const double a = -prev.pos.x() / (s.pos.x() - prev.pos.x());
      o.net_clearance = prev.pos.z() + a * (s.pos.z() - prev.pos.z()) - c.radius - table.net_top();
    }
    if (prev.pos.z() > z_land && s.pos.z() <= z_land) {
      const double a = (prev.pos.z() - z_land) / (prev.pos.z() - s.pos.z());
      o.landing = (prev.pos + a * (s.pos - prev.pos)).head<2>();
      o.landed = true;
      return o;
    }
  }
  return o;
}

// The world's racket contact (static racket pose at impact, moving with v_r, not turning) on the
// incoming ball, then world flight.
Outcome ReferenceShot(const models::BallCoefficients& c, const models::TableConfig& table, const StrikingPoint& h,
                      const Eigen::Vector3d& spin_in, const Eigen::Vector3d& normal,
                      const Eigen::Vector3d& racket_velocity) {
  models::ContactSurface racket;
  racket.normal = normal;
  racket.point_velocity = racket_velocity;
  racket.restitution = c.racket_restitution;
  racket.friction = c.racket_friction;
  models::BallState s;
  s.pos = h.pos;
  s.vel = h.vel;
  s.spin = spin_in;
  const models::ContactResult r = models::ApplyBallContact(racket, c.mass, c.radius, &s);
  EXPECT_TRUE(r.applied);
  return FlyReference(c, table, s);
}

struct Case {
  StrikingPoint h;
  Eigen::Vector3d spin = Eigen::Vector3d::Zero();
  Eigen::Vector2d target = Eigen::Vector2d::Zero();
};

// Realistic striking points (ball coming towards the robot), incoming spins and targets across
// the opponent's court.
std::vector<Case> Cases(int n, uint64_t seed) {
  common::Rng rng(seed);
  std::vector<Case> cases;
  const Eigen::Vector3d spins[] = {
      Eigen::Vector3d::Zero(),       Eigen::Vector3d(0, 120, 0), Eigen::Vector3d(0, -120, 0),
      Eigen::Vector3d(0, 0, 90),     Eigen::Vector3d(40, -60, 30)};
  for (int i = 0; i < n; ++i) {
    Case k;
    k.h.pos << rng.Uniform(-1.8, -1.6), rng.Uniform(-0.5, 0.5), rng.Uniform(0.9, 1.2);
    k.h.vel << rng.Uniform(-7.0, -4.0), rng.Uniform(-0.8, 0.8), rng.Uniform(-1.0, 2.0);
    k.spin = spins[i % 5];
    k.target << rng.Uniform(0.4, 1.2), rng.Uniform(-0.5, 0.5);
    cases.push_back(k);
  }
  return cases;
}

class HittingTest : public ::testing::Test {
 protected:
  HittingStateConfig config;
  models::TableConfig table;
  models::RacketGeometry racket;
};

TEST_F(HittingTest, InvertedRacketLandsWithinTwoCentimetresUnderWorldPhysics) {
  const RacketHittingState solver(config, table, racket);
  double max_err = 0, sum_err = 0, min_excess = 1e9;
  int raised = 0;
  const std::vector<Case> cases = Cases(300, 7);
  for (const Case& k : cases) {
    HittingState hs;
    ASSERT_EQ(solver.Compute(k.h, k.spin, k.target, &hs), HittingStatus::kOk)
        << HittingStatusName(hs.status) << " p=" << k.h.pos.transpose() << " v=" << k.h.vel.transpose();
    EXPECT_NEAR(hs.normal.norm(), 1.0, 1e-12);
    EXPECT_NEAR(hs.racket_velocity.cross(hs.normal).norm(), 0.0, 1e-9);  // v_r = s n
    EXPECT_LE(hs.residual, config.contact_tolerance);
    const Outcome o = ReferenceShot(config.nominal, table, k.h, k.spin, hs.normal, hs.racket_velocity);
    ASSERT_TRUE(o.landed);
    const double err = (o.landing - k.target).norm();
    EXPECT_LE(err, kLandingTolerance) << "p=" << k.h.pos.transpose() << " target=" << k.target.transpose();
    EXPECT_GE(o.net_clearance, config.net_clearance - kClearanceSlack);
    // The planner's own report of the modelled ball agrees with the reference.
    EXPECT_NEAR(hs.landing_error, err, 1e-3);
    EXPECT_NEAR(hs.net_clearance, o.net_clearance, 1e-3);
    max_err = std::max(max_err, err);
    sum_err += err;
    min_excess = std::min(min_excess, o.net_clearance - config.net_clearance);
    raised += hs.flight_time > config.flight_time + 1e-3;
  }
  std::printf("landing error vs world: max %.2e m, mean %.2e m over %zu shots (%d with raised flight time); "
              "smallest clearance above margin %.2e m\n",
              max_err, sum_err / cases.size(), cases.size(), raised, min_excess);
}

// The same shots through sim::BallSimulator: a racket disc moving through the impact with
// v_r, contact found by the swept test inside a 1 ms step, landing as the table contact event.
TEST_F(HittingTest, SweptRacketContactInBallSimulatorLandsOnTarget) {
  const RacketHittingState solver(config, table, racket);
  sim::BallSimulator sim(table, racket);
  sim.SetCoefficients(config.nominal);
  const double dt = 0.001;
  const double lead = 0.0205;  // the ball starts this long before the impact: mid-step contact
  double max_err = 0;
  for (const Case& k : Cases(40, 11)) {
    HittingState hs;
    ASSERT_EQ(solver.Compute(k.h, k.spin, k.target, &hs), HittingStatus::kOk);
    models::BallState start;
    start.pos = k.h.pos;
    start.vel = k.h.vel;
    start.spin = k.spin;
    for (int i = 0; i < 41; ++i) models::FlightStepRk4(config.nominal, -lead / 41, &start);  // back in time
    sim.Reset(start);
    sim::RacketMotion motion;
    motion.orient0 = motion.orient1 = Eigen::Quaterniond::FromTwoVectors(Eigen::Vector3d::UnitZ(), hs.normal);
    motion.velocity = hs.racket_velocity;
    bool hit = false, landed = false, net = false;
    Eigen::Vector2d landing = Eigen::Vector2d::Zero();
    double clearance = -1e9;
    sim::ContactEvent events[4];
    for (int step = 0; step < 3000 && !landed; ++step) {
      const double t0 = step * dt - lead;  // time relative to the impact
      motion.center0 = hs.racket_center + hs.racket_velocity * t0;
      motion.center1 = hs.racket_center + hs.racket_velocity * (t0 + dt);
      const bool racket_present = t0 < 0.03;
      const Eigen::Vector3d before = sim.state().pos;
      const int n = sim.Step(dt, &motion, racket_present ? 1 : 0, events, 4);
      const Eigen::Vector3d after = sim.state().pos;
      if (before.x() < 0.0 && after.x() >= 0.0) {
        const double a = -before.x() / (after.x() - before.x());
        clearance = before.z() + a * (after.z() - before.z()) - config.nominal.radius - table.net_top();
      }
      for (int e = 0; e < n; ++e) {
        if (events[e].kind == sim::ContactEvent::kRacket) {
          EXPECT_NEAR(t0 + events[e].time_in_step, 0.0, 1e-4);
          hit = true;
        } else if (events[e].kind == sim::ContactEvent::kNet) {
          net = true;
        } else if (events[e].kind == sim::ContactEvent::kTable && !landed) {
          landing = events[e].pos.head<2>();
          landed = true;
        }
      }
    }
    ASSERT_TRUE(hit);
    ASSERT_TRUE(landed);
    EXPECT_FALSE(net);
    const double err = (landing - k.target).norm();
    EXPECT_LE(err, kLandingTolerance) << "p=" << k.h.pos.transpose() << " target=" << k.target.transpose();
    EXPECT_GE(clearance, config.net_clearance - kClearanceSlack);
    max_err = std::max(max_err, err);
  }
  EXPECT_EQ(sim.deep_penetrations(), 0);
  std::printf("swept-contact landing error: max %.2e m\n", max_err);
}

// The reference can tell: the plain mirror law (no friction inversion) misses spinning shots.
TEST_F(HittingTest, PlainMirrorLawMissesSoTheReferenceDiscriminates) {
  const RacketHittingState solver(config, table, racket);
  const Case k = Cases(5, 3)[1];  // topspin case
  HittingState hs;
  ASSERT_EQ(solver.Compute(k.h, k.spin, k.target, &hs), HittingStatus::kOk);
  const Eigen::Vector3d dv = hs.ball_velocity_out - k.h.vel;
  const Eigen::Vector3d n = dv.normalized();
  const double s = n.dot(k.h.vel) + dv.norm() / (1.0 + config.nominal.racket_restitution);
  const Outcome naive = ReferenceShot(config.nominal, table, k.h, k.spin, n, s * n);
  ASSERT_TRUE(naive.landed);
  EXPECT_GT((naive.landing - k.target).norm(), 5 * kLandingTolerance);
}

TEST_F(HittingTest, LowStrikingPointRaisesFlightTimeToClearTheNet) {
  const RacketHittingState solver(config, table, racket);
  StrikingPoint h;
  h.pos << -1.6, 0.0, 0.84;
  h.vel << -5.0, 0.0, -0.5;
  const Eigen::Vector2d target(0.35, 0.1);
  // The preferred flight time alone would not clear: solve with a huge max_flight_time == pref.
  HittingStateConfig fixed = config;
  fixed.max_flight_time = fixed.flight_time;
  HittingState at_pref;
  ASSERT_EQ(RacketHittingState(fixed, table, racket).Compute(h, Eigen::Vector3d::Zero(), target, &at_pref),
            HittingStatus::kNetNotCleared);

  HittingState hs;
  ASSERT_EQ(solver.Compute(h, Eigen::Vector3d::Zero(), target, &hs), HittingStatus::kOk);
  EXPECT_GT(hs.flight_time, config.flight_time + 0.01);
  EXPECT_GE(hs.net_clearance, config.net_clearance - 1e-3);
  EXPECT_LE(hs.net_clearance, config.net_clearance + 5e-3);  // raised only as far as needed
  const Outcome o = ReferenceShot(config.nominal, table, h, Eigen::Vector3d::Zero(), hs.normal, hs.racket_velocity);
  ASSERT_TRUE(o.landed);
  EXPECT_LE((o.landing - target).norm(), kLandingTolerance);
  EXPECT_GE(o.net_clearance, config.net_clearance - kClearanceSlack);
  std::printf("net case: flight time %.3f s, clearance %.4f m (reference %.4f m), %d flights\n", hs.flight_time,
              hs.net_clearance, o.net_clearance, hs.iterations);
}

TEST_F(HittingTest, ImpossibleClearanceIsReported) {
  HittingStateConfig c = config;
  c.max_flight_time = 0.5;
  c.net_clearance = 0.5;
  StrikingPoint h;
  h.pos << -1.6, 0.0, 0.84;
  h.vel << -5.0, 0.0, -0.5;
  HittingState hs;
  EXPECT_EQ(RacketHittingState(c, table, racket).Compute(h, Eigen::Vector3d::Zero(), Eigen::Vector2d(0.35, 0), &hs),
            HittingStatus::kNetNotCleared);
  EXPECT_FALSE(hs.converged);
}

TEST_F(HittingTest, BadInput) {
  const RacketHittingState solver(config, table, racket);
  StrikingPoint h;
  h.pos << -1.7, 0.0, 1.0;
  h.vel << -5.0, 0.0, 0.5;
  HittingState hs;
  EXPECT_EQ(solver.Compute(h, Eigen::Vector3d::Zero(), Eigen::Vector2d(-0.6, 0.0), &hs), HittingStatus::kBadInput);
  EXPECT_EQ(solver.Compute(h, Eigen::Vector3d::Zero(), Eigen::Vector2d(0.6, 0.9), &hs), HittingStatus::kBadInput);
  EXPECT_EQ(solver.Compute(h, Eigen::Vector3d::Zero(), Eigen::Vector2d(1.5, 0.0), &hs), HittingStatus::kBadInput);
  EXPECT_EQ(solver.Compute(h, Eigen::Vector3d::Zero(), Eigen::Vector2d(NAN, 0.0), &hs), HittingStatus::kBadInput);
  StrikingPoint beyond = h;
  beyond.pos.x() = 0.3;
  EXPECT_EQ(solver.Compute(beyond, Eigen::Vector3d::Zero(), Eigen::Vector2d(0.8, 0.0), &hs), HittingStatus::kBadInput);
  StrikingPoint under = h;
  under.pos << -1.0, 0.0, 0.7;  // inside the table
  EXPECT_EQ(solver.Compute(under, Eigen::Vector3d::Zero(), Eigen::Vector2d(0.8, 0.0), &hs), HittingStatus::kBadInput);
  EXPECT_FALSE(hs.converged);
  // The configured-target overload.
  EXPECT_EQ(solver.Compute(h, Eigen::Vector3d::Zero(), &hs), HittingStatus::kOk);
  EXPECT_LE(hs.landing_error, 1e-3);
}

// Without Magnus in the solve the racket is still found, and the reported landing (flown with
// Magnus under the full nominal model) tells how far off the shot really is.
TEST_F(HittingTest, WithoutMagnusTheReportedLandingIsTheTrueOne) {
  HittingStateConfig c = config;
  c.use_magnus = false;
  const RacketHittingState solver(c, table, racket);
  const Case k = Cases(5, 5)[2];
  HittingState hs;
  ASSERT_EQ(solver.Compute(k.h, k.spin, k.target, &hs), HittingStatus::kOk);
  const Outcome o = ReferenceShot(c.nominal, table, k.h, k.spin, hs.normal, hs.racket_velocity);
  ASSERT_TRUE(o.landed);
  EXPECT_NEAR(hs.landing_error, (o.landing - k.target).norm(), 1e-3);
  EXPECT_GT(hs.landing_error, kLandingTolerance);  // the outgoing spin matters
}

TEST_F(HittingTest, ComputeDoesNotAllocate) {
  const RacketHittingState solver(config, table, racket);
  const std::vector<Case> cases = Cases(20, 13);
  HittingState hs;
  const long before = ttbot::test_support::Allocations();
  for (const Case& k : cases) solver.Compute(k.h, k.spin, k.target, &hs);
  EXPECT_EQ(ttbot::test_support::Allocations() - before, 0);
}

TEST_F(HittingTest, ConfigCheckAndTargetDraw) {
  HittingStateConfig c;
  c.max_flight_time = 0.3;
  EXPECT_THROW(RacketHittingState(c, table, racket), std::invalid_argument);
  c = HittingStateConfig{};
  c.integration_dt = 0.5;
  EXPECT_THROW(RacketHittingState(c, table, racket), std::invalid_argument);
  c = HittingStateConfig{};
  c.target_spread = {0.1, 0.2};
  common::Rng rng(1);
  double max_dx = 0, max_dy = 0;
  for (int i = 0; i < 500; ++i) {
    const Eigen::Vector2d t = DrawLandingTarget(c, &rng);
    max_dx = std::max(max_dx, std::abs(t.x() - c.target[0]));
    max_dy = std::max(max_dy, std::abs(t.y() - c.target[1]));
  }
  EXPECT_LE(max_dx, 0.1);
  EXPECT_GT(max_dx, 0.09);
  EXPECT_LE(max_dy, 0.2);
  EXPECT_GT(max_dy, 0.18);
  EXPECT_STREQ(HittingStatusName(HittingStatus::kNetNotCleared), "net_not_cleared");
}

// Cost of one Compute over typical shots (run with --gtest_also_run_disabled_tests). The
// flight count is the machine-independent part of the cost; wall-clock tails include whatever
// else the machine runs.
TEST_F(HittingTest, DISABLED_Timing) {
  const RacketHittingState solver(config, table, racket);
  const std::vector<Case> cases = Cases(500, 17);
  std::vector<double> us;
  std::vector<int> flights;
  HittingState hs;
  int ok = 0;
  for (int rep = 0; rep < 3; ++rep) {
    us.clear();
    flights.clear();
    ok = 0;
    for (const Case& k : cases) {
      const auto t0 = std::chrono::steady_clock::now();
      solver.Compute(k.h, k.spin, k.target, &hs);
      const auto t1 = std::chrono::steady_clock::now();
      us.push_back(std::chrono::duration<double, std::micro>(t1 - t0).count());
      flights.push_back(hs.iterations);
      ok += hs.converged;
    }
  }
  double total_us = 0, total_flights = 0;
  for (size_t i = 0; i < us.size(); ++i) total_us += us[i], total_flights += flights[i];
  std::sort(us.begin(), us.end());
  std::sort(flights.begin(), flights.end());
  const size_t n = us.size();
  std::printf("Compute over %zu shots (%d ok): median %.1f us, p90 %.1f us, p99 %.1f us, max %.1f us; "
              "flights median %d, p99 %d, max %d; %.2f us per flight\n",
              n, ok, us[n / 2], us[n * 9 / 10], us[n * 99 / 100], us.back(), flights[n / 2], flights[n * 99 / 100],
              flights.back(), total_us / total_flights);
}

}  // namespace
}  // namespace ttbot::planning
