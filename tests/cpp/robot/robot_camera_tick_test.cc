// The robot's ball camera tick on a clock that has not moved: a realtime tick that runs late can
// read the time the previous tick read (the world has not stepped in between). Nothing new has been
// exposed then, so the robot neither takes a frame set nor triggers an exposure.
#include <gtest/gtest.h>

#include <array>

#include "planning/configured_parts.h"
#include "robot/robot.h"
#include "sim/world/camera_rig.h"

namespace ttbot::robot {
namespace {

struct SetClock : Clock {
  double t = 1.0;
  double Now() const override { return t; }
};

struct StillArm : ArmPort {
  ArmMeasurement m;
  const ArmMeasurement& Read() override { return m; }
  void CommandTorque(const models::JointVector&) override {}
};

// Delivers an empty frame set (every camera saw nothing) at the time it is asked for.
struct CountingCameras : BallCameraPort {
  static constexpr int kCameras = 4;
  std::array<perception::CameraCandidates, kCameras> none{};
  int takes = 0, exposures = 0;
  int num_cameras() const override { return kCameras; }
  bool Take(double now, bool, BallFrameSet* out) override {
    ++takes;
    out->t = now;
    out->n_cameras = kCameras;
    out->candidates = none.data();
    return true;
  }
  void Expose(double, const Eigen::Vector2d*, const bool*) override { ++exposures; }
};

TEST(RobotCameraTick, AClockThatHasNotMovedTakesAndExposesNothing) {
  RobotConfig config;
  for (const auto& c : sim::CameraRig{}.ball_cameras) config.ball_cameras.push_back(perception::CameraModel::FromConfig(c));
  ASSERT_EQ(config.ball_cameras.size(), static_cast<size_t>(CountingCameras::kCameras));
  SetClock clock;
  StillArm arm;
  CountingCameras cameras;
  RobotPorts ports;
  ports.clock = &clock;
  ports.arm = &arm;
  ports.ball_cameras = &cameras;
  RobotParts parts;
  parts.policy = planning::MakeConfiguredPolicy(config.strike);
  parts.selector = planning::MakeConfiguredSelector(config.strike);
  wire::Publisher publisher{wire::Publisher::DiscardAll{}};
  Robot robot(config, ports, std::move(parts), &publisher);

  robot.BallCameras(false);
  EXPECT_EQ(cameras.takes, 1);
  EXPECT_EQ(cameras.exposures, 1);
  robot.BallCameras(false);  // the same clock reading
  EXPECT_EQ(cameras.takes, 1);
  EXPECT_EQ(cameras.exposures, 1);
  clock.t += 0.005;
  robot.BallCameras(false);
  EXPECT_EQ(cameras.takes, 2);
  EXPECT_EQ(cameras.exposures, 2);
  clock.t -= 0.001;  // nor does a clock that went back
  robot.BallCameras(false);
  EXPECT_EQ(cameras.takes, 2);
}

}  // namespace
}  // namespace ttbot::robot
