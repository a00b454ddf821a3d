// The drawn opponent holds its racket: limb lengths are the configured ones, the hand sits on the
// handle's line in the blade plane, and the elbow bends down.
#include "sim/imaging/opponent_figure.h"

#include <gtest/gtest.h>

#include <Eigen/Geometry>

#include "common/random.h"

namespace ttbot::sim {
namespace {

TEST(OpponentFigure, ArmHoldsTheHandleWithItsOwnLengths) {
  common::Rng rng(7);
  const models::RacketGeometry g;
  const OpponentFigureConfig c;
  int reached = 0;
  for (int i = 0; i < 300; ++i) {
    sim::RacketState r;
    r.center = Eigen::Vector3d(rng.Uniform(1.4, 2.4), rng.Uniform(-0.9, 0.9), rng.Uniform(0.6, 1.6));
    r.normal = Eigen::Vector3d(-1, rng.Uniform(-0.5, 0.5), rng.Uniform(-0.5, 0.5)).normalized();
    const OpponentFigure f = PoseOpponentFigure(r, g, c);
    EXPECT_NEAR((f.elbow - f.shoulder).norm(), c.upper_arm, 1e-9);
    EXPECT_NEAR((f.hand - f.elbow).norm(), c.forearm, 1e-9);
    EXPECT_NEAR((f.handle_root - r.center).norm(), g.radius, 1e-9);
    EXPECT_NEAR((f.handle_root - r.center).dot(r.normal), 0.0, 1e-9);  // in the blade plane
    EXPECT_LT(f.elbow.z(), std::max(f.shoulder.z(), f.hand.z()) + 1e-9);
    EXPECT_GE(f.hip.x(), c.stand_min_x);
    const Eigen::Vector3d handle_end = f.handle_root + c.handle_length * (f.handle_root - r.center).normalized();
    if ((f.hand - handle_end).norm() < 1e-6) ++reached;
  }
  // Most poses of the opponent's stroke volume are within the arm's reach.
  EXPECT_GT(reached, 150);
}

}  // namespace
}  // namespace ttbot::sim
