// BallSimulator against analytic cases: straight-line time of impact, restitution of the
// normal speed, the mirror law on a moving racket, and no tunnelling through the net.
#include "sim/world/ball_simulator.h"

#include <gtest/gtest.h>

#include <cmath>

#include "models/ball_contact.h"

namespace ttbot::sim {
namespace {

BallCoefficients NoAir() {
  BallCoefficients c;
  c.gravity = 0.0;
  c.k_drag = 0.0;
  c.k_magnus = 0.0;
  return c;
}

// Without gravity and air the ball moves on a straight line, so a ball shot down at speed v
// from height z0 touches the table top (z = h + r) at t* = (z0 − h − r) / v exactly.
TEST(BallSimulatorTest, TimeOfImpactOnTableMatchesStraightLine) {
  TableConfig table;
  BallSimulator sim(table, RacketGeometry{});
  const BallCoefficients c = NoAir();
  sim.SetCoefficients(c);
  for (double v : {1.0, 5.0, 13.7, 25.0}) {
    const double z0 = table.height + c.radius + 0.5 * v * 1e-3 + 0.3e-3;  // impact inside the step
    BallState s;
    s.pos = {-0.5, 0.1, z0};
    s.vel = {0.0, 0.0, -v};
    sim.Reset(s);
    ContactEvent ev[4];
    const int n = sim.Step(1e-3, nullptr, 0, ev, 4);
    ASSERT_EQ(n, 1) << v;
    const double t_star = (z0 - table.height - c.radius) / v;
    EXPECT_EQ(ev[0].kind, ContactEvent::kTable);
    // The advancement stops within kHitTolerance of the surface, before it.
    EXPECT_LE(ev[0].time_in_step, t_star + 1e-15) << v;
    EXPECT_GE(ev[0].time_in_step, t_star - BallSimulator::kHitTolerance / v) << v;
    EXPECT_NEAR(ev[0].normal_speed_in, v, 1e-12);
    EXPECT_NEAR(ev[0].normal_speed_out / ev[0].normal_speed_in, c.table_restitution, 1e-12);
    // After the bounce the ball rises at e v for the rest of the step, from at most
    // kHitTolerance above the surface.
    const double z_end = table.height + c.radius + c.table_restitution * v * (1e-3 - t_star);
    EXPECT_NEAR(sim.state().pos.z(), z_end, 2 * BallSimulator::kHitTolerance) << v;
  }
}

// A racket moving at u along its normal towards a ball at rest: the mirror law gives the ball
// (1 + e_r) u.
TEST(BallSimulatorTest, MovingRacketFollowsMirrorLaw) {
  BallSimulator sim(TableConfig{}, RacketGeometry{});
  const BallCoefficients c = NoAir();
  sim.SetCoefficients(c);
  BallState s;
  s.pos = {-1.5, 0.0, 1.2};
  sim.Reset(s);
  const double u = 10.0, dt = 1e-3;
  RacketMotion r;
  r.center0 = s.pos - Eigen::Vector3d(0.05, 0, 0);
  // Disc normal (local +z) along world +x.
  r.orient0 = r.orient1 = Eigen::Quaterniond(Eigen::AngleAxisd(M_PI / 2, Eigen::Vector3d::UnitY()));
  r.velocity = {u, 0, 0};
  r.id = 7;
  int hits = 0;
  for (int k = 0; k < 20; ++k) {
    r.center1 = r.center0 + dt * r.velocity;
    ContactEvent ev[4];
    const int n = sim.Step(dt, &r, 1, ev, 4);
    for (int i = 0; i < n; ++i) {
      EXPECT_EQ(ev[i].kind, ContactEvent::kRacket);
      EXPECT_EQ(ev[i].racket_id, 7);
      ++hits;
    }
    r.center0 = r.center1;
  }
  EXPECT_EQ(hits, 1);
  EXPECT_NEAR(sim.state().vel.x(), (1.0 + c.racket_restitution) * u, 1e-9);
  EXPECT_NEAR(sim.state().vel.y(), 0.0, 1e-12);
  EXPECT_EQ(sim.deep_penetrations(), 0);
}

// A 25 m/s ball moves 25 mm per 1 ms step, six times the net's thickness: it must bounce.
TEST(BallSimulatorTest, FastBallDoesNotTunnelThroughNet) {
  TableConfig table;
  BallSimulator sim(table, RacketGeometry{});
  sim.SetCoefficients(BallCoefficients{});
  BallState s;
  s.pos = {-0.3, 0.2, table.height + 0.08};
  s.vel = {25.0, 0.0, 0.0};
  sim.Reset(s);
  ContactEvent ev[8];
  bool hit_net = false;
  for (int k = 0; k < 100; ++k) {
    const int n = sim.Step(1e-3, nullptr, 0, ev, 8);
    for (int i = 0; i < n; ++i) hit_net |= ev[i].kind == ContactEvent::kNet;
  }
  EXPECT_TRUE(hit_net);
  EXPECT_LT(sim.state().pos.x(), 0.0);
}

// Step's cost is measured by `ttbot-bench` (benchmarks print figures; tests do not time).

}  // namespace
}  // namespace ttbot::sim
