// The simulated opponent cameras under the world's faults (rt/sim_ports.h): a dead opponent
// camera delivers no frame from its time on, in both racket modes, while the others go on.
#include "rt/sim_ports.h"

#include <gtest/gtest.h>

#include <Eigen/Geometry>

#include "sim/world/world_config.h"

namespace ttbot::rt {
namespace {

TEST(SimOpponentCameras, DeadCamerasDeliverNothingFromTheirTime) {
  const sim::WorldConfig wc;
  sim::CameraFaultsConfig faults;
  faults.dead_opponent_cameras = {1};
  faults.dead_from_s = 0.5;
  for (const RacketSource source : {RacketSource::kImages, RacketSource::kProjected}) {
    RacketPerceptionConfig rc;
    rc.source = source;
    rc.images.drop_probability = 0;
    rc.drop_probability = 0;
    SimOpponentCameras cameras(nullptr, wc.cameras.opponent_cameras, rc, wc, 5, faults);
    sim::RacketState r;
    r.center = Eigen::Vector3d(1.9, 0.0, 1.05);
    r.normal = Eigen::Vector3d(-1, 0, 0);
    r.orientation = Eigen::Quaterniond::FromTwoVectors(Eigen::Vector3d::UnitZ(), r.normal);
    int before[3] = {0, 0, 0}, after[3] = {0, 0, 0};
    for (int k = 0; k < 60; ++k) {
      const double t = k / 60.0;
      cameras.SetScene(r, Eigen::Vector3d(0, 0, 1), false);
      cameras.Expose(t);
      for (int c = 0; c < 3; ++c) {
        const bool frame = cameras.Read(c).kind != robot::OpponentFrame::Kind::kNone;
        (t < 0.5 ? before : after)[c] += frame;
      }
    }
    for (int c = 0; c < 3; ++c) {
      EXPECT_EQ(before[c], 30) << static_cast<int>(source) << " camera " << c;
      EXPECT_EQ(after[c], c == 1 ? 0 : 30) << static_cast<int>(source) << " camera " << c;
    }
  }
}

}  // namespace
}  // namespace ttbot::rt
