// The World: launcher serves on schedule, the ball's truth look-ahead equals what then happens,
// and stepping is deterministic per seed.
#include "sim/world/world.h"

#include <gtest/gtest.h>

namespace ttbot::sim {
namespace {

TEST(World, ServesFollowTheLauncherSchedule) {
  WorldConfig c;
  c.launcher.first_serve_time = 0.5;
  c.launcher.serve_interval = 1.5;
  World w(c, 0.001, 3);
  EXPECT_EQ(w.flight_id(), 0);
  for (int k = 0; k < 499; ++k) w.Step();
  EXPECT_EQ(w.flight_id(), 0);  // t = 0.499 s
  w.Step();
  EXPECT_EQ(w.flight_id(), 1);  // t = 0.5 s
  EXPECT_TRUE(w.ball().in_play);
  for (int k = 0; k < 1500; ++k) w.Step();
  EXPECT_EQ(w.flight_id(), 2);  // t = 2.0 s
  w.set_serving(false);
  for (int k = 0; k < 3000; ++k) w.Step();
  EXPECT_EQ(w.flight_id(), 2);  // paused
  w.ServeNow();
  EXPECT_EQ(w.flight_id(), 3);
}

TEST(World, TruthLookAheadMatchesTheFlight) {
  WorldConfig c;
  c.launcher.first_serve_time = 0.1;
  World w(c, 0.001, 11);
  while (w.flight_id() == 0) w.Step();
  // A plane on the robot's half but in front of the robot's racket, so no racket interferes.
  const double plane_x = -1.2;
  double t_pred;
  Eigen::Vector3d p_pred, v_pred;
  ASSERT_TRUE(w.TruthPlaneCrossing(plane_x, 2.0, &t_pred, &p_pred, &v_pred));
  Eigen::Vector3d prev = w.ball().state.pos;
  double t_prev = w.time();
  while (!(prev.x() > plane_x && w.ball().state.pos.x() <= plane_x)) {
    prev = w.ball().state.pos;
    t_prev = w.time();
    w.Step();
    ASSERT_LT(w.time(), 3.0);
  }
  const double a = (prev.x() - plane_x) / (prev.x() - w.ball().state.pos.x());
  EXPECT_NEAR(t_pred, t_prev + a * w.dt(), 1e-12);
  EXPECT_LT((p_pred - (prev + a * (w.ball().state.pos - prev))).norm(), 1e-9);
  EXPECT_GT(w.contacts(Contact::kTable), 0);  // it bounced on the robot's half first
  EXPECT_LT(p_pred.z(), 1.5);
}

TEST(World, SameSeedSameWorld) {
  WorldConfig c;
  World a(c, 0.001, 5), b(c, 0.001, 5), d(c, 0.001, 6);
  for (int k = 0; k < 2500; ++k) {
    a.Step();
    b.Step();
    d.Step();
  }
  EXPECT_EQ(a.ball().state.pos, b.ball().state.pos);
  EXPECT_EQ(a.arm().q, b.arm().q);
  EXPECT_NE(a.ball().state.pos, d.ball().state.pos);
}

}  // namespace
}  // namespace ttbot::sim
