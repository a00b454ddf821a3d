// The racket pipeline on rendered images (rt/sim_ports.h's opponent camera images into
// robot/racket_tracking.h: CRF trackers, racket pixels, 3-D pose): a scripted slow sweep of the blade, once facing the robot
// and once turning edge-on to one camera while tracked (as in a stroke; from a cold start the thin
// view of the nearest camera loses to clutter); centre and normal against the scripted truth.
#include "robot/racket_tracking.h"
#include "rt/sim_ports.h"

#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <vector>

#include "sim/world/world_config.h"

namespace ttbot::rt {
namespace {

struct Errors {
  double center_cm_median, normal_deg_median;
  int estimates, frames;
};

double Median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  return v.empty() ? NAN : v[v.size() / 2];
}

// The blade sweeps 0.6 m sideways in 2 s at (x, z) = (1.9, 1.05); `normal_of(center, t)` sets its face.
template <class NormalOf>
Errors Sweep(NormalOf normal_of, bool edge_only = false) {
  const sim::WorldConfig wc;
  std::vector<perception::CameraModel> cams;
  for (const auto& c : wc.cameras.opponent_cameras) cams.push_back(perception::CameraModel::FromConfig(c));
  RacketPerceptionConfig rc;
  rc.images.drop_probability = 0;
  SimOpponentCameras cameras(nullptr, wc.cameras.opponent_cameras, rc, wc, 5);
  robot::RacketTracking perception(&cameras, cams, RobotPart(rc), wc.racket, 0.02, 5);
  std::vector<double> dc, dn;
  Errors e{};
  sim::RacketState prev;
  bool have_prev = false;
  for (int k = 0; k <= 120; ++k) {
    const double t = k / 60.0;
    sim::RacketState r;
    r.center = Eigen::Vector3d(1.9, -0.3 + 0.3 * t, 1.05);
    r.normal = normal_of(r.center, t);
    r.orientation = Eigen::Quaterniond::FromTwoVectors(Eigen::Vector3d::UnitZ(), r.normal);
    r.velocity = Eigen::Vector3d(0, 0.3, 0);
    perception::RacketPoseEstimate est;
    const bool got = perception.Collect(true, &est);
    if (got && have_prev && k > 10 && (!edge_only || t > 0.55)) {  // (the trackers settle first)
      ++e.frames;
      if (est.ok) {
        ++e.estimates;
        dc.push_back(100 * (est.center - prev.center).norm());
        dn.push_back(std::acos(std::clamp(est.normal.dot(prev.normal), -1.0, 1.0)) * 180 / M_PI);
      }
    }
    cameras.SetScene(r, Eigen::Vector3d(0, 0, -1), false);
    perception.Submit(t, nullptr);
    prev = r;
    have_prev = true;
  }
  e.center_cm_median = Median(dc);
  e.normal_deg_median = Median(dn);
  return e;
}

TEST(RacketPerception, ImagesGiveTheBladeWithinACentimetreAndFiveDegrees) {
  const Errors e = Sweep([](const Eigen::Vector3d&, double) { return Eigen::Vector3d(-1, 0.15, 0.25).normalized(); });
  std::printf("facing the robot: %d/%d frame sets estimated, centre median %.2f cm, normal median %.2f deg\n",
              e.estimates, e.frames, e.center_cm_median, e.normal_deg_median);
  EXPECT_GE(e.estimates, 0.95 * e.frames);
  EXPECT_LE(e.center_cm_median, 1.0);
  EXPECT_LE(e.normal_deg_median, 5.0);
}

TEST(RacketPerception, ImagesGiveTheBladeWhileOneCameraSeesItEdgeOn) {
  // The blade plane contains opponent camera 1's centre: that camera sees only its edge; the face
  // turned towards the other two as far as that allows.
  const sim::WorldConfig wc;
  const Eigen::Vector3d cam1(wc.cameras.opponent_cameras[1].position.data());
  const Eigen::Vector3d cam0(wc.cameras.opponent_cameras[0].position.data());
  const Eigen::Vector3d cam2(wc.cameras.opponent_cameras[2].position.data());
  const Eigen::Vector3d facing = Eigen::Vector3d(-1, 0.15, 0.25).normalized();
  const Errors e = Sweep([&](const Eigen::Vector3d& c, double t) {
    const Eigen::Vector3d ray = (cam1 - c).normalized();
    Eigen::Vector3d towards = ((cam0 - c).normalized() + (cam2 - c).normalized()).normalized();
    const Eigen::Vector3d edge = (towards - towards.dot(ray) * ray).normalized();  // ⟂ to camera 1's ray
    // Facing the robot for 0.2 s, turning edge-on over the next 0.3 s (the trackers follow it in).
    const double s = std::clamp((t - 0.2) / 0.3, 0.0, 1.0);
    return Eigen::Vector3d(((1 - s) * facing + s * edge).normalized());
  }, /*edge_only=*/true);
  std::printf("edge-on to camera 1: %d/%d frame sets estimated, centre median %.2f cm, normal median %.2f deg\n",
              e.estimates, e.frames, e.center_cm_median, e.normal_deg_median);
  EXPECT_GE(e.estimates, 0.9 * e.frames);
  EXPECT_LE(e.center_cm_median, 1.0);
  EXPECT_LE(e.normal_deg_median, 5.0);
}

// SwapTrackers: refused while a frame set is in flight; between Collect
// and Submit it takes well under a millisecond (pointer swaps and three marginal copies) of the
// racket tick's 16.7 ms, and the next frame sets use the new trackers.
TEST(RacketTracking, SwapTrackersOnlyWhileIdleAndFast) {
  const sim::WorldConfig wc;
  std::vector<perception::CameraModel> cams;
  for (const auto& c : wc.cameras.opponent_cameras) cams.push_back(perception::CameraModel::FromConfig(c));
  RacketPerceptionConfig rc;
  SimOpponentCameras cameras(nullptr, wc.cameras.opponent_cameras, rc, wc, 5);
  robot::RacketTracking perception(&cameras, cams, RobotPart(rc), wc.racket, 0.02, 5);
  const auto model = perception::LoadRacketTrackerModel(perception::DefaultRacketTrackerModelPath());
  auto fresh = [&] {
    std::vector<std::unique_ptr<perception::RacketCrfTracker>> t;
    for (const auto& c : wc.cameras.opponent_cameras)
      t.push_back(std::make_unique<perception::RacketCrfTracker>(model, c.width, c.height));
    return t;
  };
  sim::RacketState r;
  r.center = Eigen::Vector3d(1.9, 0.0, 1.05);
  r.normal = Eigen::Vector3d(-1, 0.15, 0.25).normalized();
  r.orientation = Eigen::Quaterniond::FromTwoVectors(Eigen::Vector3d::UnitZ(), r.normal);
  perception::RacketPoseEstimate e;
  double slowest_us = 0, fastest_build_us = 1e300;
  for (int k = 0; k < 12; ++k) {
    perception.Collect(true, &e);
    if (k % 3 == 2) {
      const auto b0 = std::chrono::steady_clock::now();
      auto trackers = fresh();
      fastest_build_us = std::min(fastest_build_us,
                                  std::chrono::duration<double, std::micro>(std::chrono::steady_clock::now() - b0).count());
      const auto t0 = std::chrono::steady_clock::now();
      ASSERT_TRUE(perception.SwapTrackers(&trackers, 100 + k));
      slowest_us = std::max(slowest_us, std::chrono::duration<double, std::micro>(std::chrono::steady_clock::now() - t0).count());
      EXPECT_EQ(perception.model_version(), 100 + k);
    }
    cameras.SetScene(r, Eigen::Vector3d(0, 0, -1), false);
    ASSERT_TRUE(perception.Submit(k / 60.0, nullptr));
    auto busy = fresh();
    EXPECT_FALSE(perception.SwapTrackers(&busy, 999));  // a frame set in flight
    EXPECT_NE(perception.model_version(), 999);
  }
  perception.Collect(true, &e);
  EXPECT_EQ(perception.collected_model_version(), 111);
  EXPECT_TRUE(e.ok);
  // Against a reference measured in the same run (a wall-clock bound flakes on a loaded machine):
  // the swap hands over pointers, so even its slowest must beat building the trackers it takes.
  std::printf("SwapTrackers (3 cameras, 640x480): slowest %.0f us; building 3 trackers: fastest %.0f us\n", slowest_us,
              fastest_build_us);
  EXPECT_LT(slowest_us, fastest_build_us);
}

}  // namespace
}  // namespace ttbot::rt
