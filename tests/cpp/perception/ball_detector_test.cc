// Ball detection on rendered images of served flights through the four ball cameras of the
// rig, with the static and moving ball-coloured distractors present: centroid accuracy
// against the projected true centre, detection and false-detection rates, and the 3-D error
// of triangulating the detections; ROI tracking losing and re-acquiring the ball; no heap
// allocation per frame; bad input.
#include "perception/ball_detector.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <memory>
#include <vector>

#include "perception/triangulation.h"
#include "sim/imaging/ball_camera_renderer.h"
#include "sim/imaging/served_flights.h"
#include "sim/world/camera_rig.h"
#include "support/allocation_counter.h"

namespace ttbot::perception {
namespace {

constexpr double kBallRadius = 0.02;
constexpr double kMatchPx = 3.0;  // a detection this close to the true centre is the ball
constexpr double kTriangulateScore = 0.3;  // above the static blobs' (≤ static_penalty)
constexpr double kFalsePoint = 0.05;  // [m] a 3D point this far from the ball is false

struct Rig {
  std::vector<CameraModel> cams;
  std::vector<std::unique_ptr<sim::BallCameraRenderer>> renderers;
  std::vector<std::unique_ptr<BallDetector>> detectors;
  explicit Rig(const std::array<double, 5>& lens = {0, 0, 0, 0, 0}, const sim::BallImageConfig& image = {}) {
    int i = 0;
    for (const auto& c : sim::CameraRig{}.ball_cameras) {
      cams.push_back(CameraModel::FromConfig(c, lens));
      renderers.push_back(std::make_unique<sim::BallCameraRenderer>(cams.back(), models::TableConfig{}, kBallRadius,
                                                                        image, 100 + i++));
      detectors.push_back(std::make_unique<BallDetector>(BallDetectorConfig{}, c.width, c.height));
    }
  }
};

// Visible: the projected centre well inside the image and the ball not behind the table.
bool Visible(const sim::BallCameraRenderer& r) {
  const auto& b = r.last_ball();
  return b.drawn && b.visible_fraction > 0.95 && r.camera().InImage(b.centre_px, b.radius_px + 2.0);
}

// The whole chain on served flights; `lens` distorts every camera (the renderer projects
// through it, the detector works on distorted pixels, the triangulator undistorts).
void ServesThroughTheRig(const std::array<double, 5>& lens, int n_serves) {
  Rig rig(lens);
  const auto frames = sim::ServedFlights(n_serves, 11);
  const Triangulator tri(rig.cams.data(), 4);
  int visible = 0, detected = 0, best_right = 0, false_best = 0, reported_when_absent = 0, absent = 0;
  double sum2 = 0, worst = 0;
  Eigen::Vector2d bias = Eigen::Vector2d::Zero();
  int sets2 = 0, points4 = 0, points3 = 0, false4 = 0, false3 = 0;
  double sum2_3d = 0, sum2_3d_3 = 0;
  std::vector<int> per_cam_visible(4, 0), per_cam_detected(4, 0);
  for (const auto& f : frames) {
    Observation obs[4];
    int n_obs = 0, n_visible = 0;
    Observation obs3[4];
    int n_obs3 = 0;
    for (int c = 0; c < 4; ++c) {
      const cv::Mat* img = nullptr;
      ASSERT_TRUE(rig.renderers[c]->Render(f.t, f.pos, f.vel, true, &f.figure, &f.racket, &img));
      BallDetection det[8];
      const int n = rig.detectors[c]->Detect(*img, det, 8);
      const bool vis = Visible(*rig.renderers[c]);
      const Eigen::Vector2d truth = rig.renderers[c]->last_ball().centre_px;
      if (vis) {
        ++visible, ++per_cam_visible[c], ++n_visible;
        int match = -1;
        for (int k = 0; k < n && match < 0; ++k)
          if ((det[k].pixel - truth).norm() < kMatchPx) match = k;
        if (match >= 0) {
          ++detected, ++per_cam_detected[c];
          const double e = (det[match].pixel - truth).norm();
          sum2 += e * e, worst = std::max(worst, e);
          bias += det[match].pixel - truth;
        }
        if (n > 0 && (det[0].pixel - truth).norm() < kMatchPx) ++best_right;
        if (n > 0 && (det[0].pixel - truth).norm() > 2 * kMatchPx) ++false_best;
      } else if (!rig.renderers[c]->last_ball().drawn) {
        ++absent;
        reported_when_absent += n > 0;
      }
      if (n > 0 && det[0].score >= kTriangulateScore) {
        obs[n_obs++] = {c, det[0].pixel};
        if (c != 0) obs3[n_obs3++] = {c, det[0].pixel};
      }
    }
    if (n_visible < 2) continue;
    ++sets2;
    TriangulationResult r;
    if (tri.Solve(obs, n_obs, &r)) {
      const double e2 = (r.point - f.pos).squaredNorm();
      if (e2 > kFalsePoint * kFalsePoint) {
        ++false4;
        std::printf("false point t %.3f: error %.3f m, %d views, inliers %d%d%d%d\n", f.t, std::sqrt(e2), r.views,
                    r.inlier[0], r.inlier[1], r.inlier[2], r.inlier[3]);
      } else {
        ++points4, sum2_3d += e2;
      }
    }
    if (tri.Solve(obs3, n_obs3, &r)) {
      const double e2 = (r.point - f.pos).squaredNorm();
      if (e2 > kFalsePoint * kFalsePoint) ++false3; else ++points3, sum2_3d_3 += e2;
    }
  }
  const double rms = std::sqrt(sum2 / detected);
  const double rate = static_cast<double>(detected) / visible;
  const double rms3d = std::sqrt(sum2_3d / points4), rms3d_3 = std::sqrt(sum2_3d_3 / points3);
  std::printf("%zu frame sets, %d camera frames with the ball visible\n", frames.size(), visible);
  for (int c = 0; c < 4; ++c) std::printf("  camera %d: %d / %d detected\n", c, per_cam_detected[c], per_cam_visible[c]);
  bias /= detected;
  std::printf("detected %.2f %% (best candidate right %.2f %%, best candidate wrong %.2f %%), centroid RMS %.3f px "
              "(mean %+.3f %+.3f px), worst %.3f px; absent-ball frames with a report %d / %d\n",
              100.0 * rate, 100.0 * best_right / visible, 100.0 * false_best / visible, rms, bias.x(), bias.y(), worst,
              reported_when_absent, absent);
  std::printf("3D: 4 cameras %d points of %d sets, RMS %.2f mm, %d false; without camera 0 %d points, RMS %.2f mm, "
              "%d false\n", points4, sets2, 1e3 * rms3d, false4, points3, 1e3 * rms3d_3, false3);
  EXPECT_GE(visible, 250 * n_serves);
  EXPECT_GE(rate, 0.99);
  EXPECT_LE(rms, 0.3);
  EXPECT_LE(static_cast<double>(false_best) / visible, 0.01);
  EXPECT_GE(static_cast<double>(points4) / sets2, 0.99);
  EXPECT_LE(rms3d, 3e-3);
  EXPECT_LE(rms3d_3, 6e-3);
  EXPECT_LE(false4, sets2 / 200);
  EXPECT_LE(false3, sets2 / 200);
}

TEST(BallDetector, ServesThroughTheRig) { ServesThroughTheRig({0, 0, 0, 0, 0}, 8); }

TEST(BallDetector, ServesThroughTheRigWithLensDistortion) {
  ServesThroughTheRig({-0.21, 0.06, 8e-4, -5e-4, -0.01}, 4);
}

TEST(BallDetector, RoiLosesTheBallWhenItLeavesAndReacquiresIt) {
  // Camera 0 sees serves leave at the bottom of the image; the next serve enters again.
  Rig rig;
  const auto frames = sim::ServedFlights(5, 21);
  BallDetector& det = *rig.detectors[0];
  sim::BallCameraRenderer& ren = *rig.renderers[0];
  int left = 0, lost_ok = 0, entered = 0, reacquired_ok = 0, frames_out = 0, frames_in = 0;
  bool was_outside = true, was_visible = false;
  for (const auto& f : frames) {
    const cv::Mat* img = nullptr;
    ASSERT_TRUE(ren.Render(f.t, f.pos, f.vel, true, &f.figure, &f.racket, &img));
    BallDetection d[8];
    const int n = det.Detect(*img, d, 8);
    const auto& b = ren.last_ball();
    const bool outside = !ren.camera().InImage(b.centre_px, -(b.radius_px + 1.0));
    const bool visible = Visible(ren);
    if (!was_outside && outside) ++left, frames_out = 0;
    if (outside && ++frames_out == det.config().lost_after + 1) lost_ok += !det.tracking();
    if (!was_visible && visible) ++entered, frames_in = 0;
    if (visible && ++frames_in == 3)
      reacquired_ok += det.tracking() && n > 0 && (d[0].pixel - b.centre_px).norm() < 1.0;
    was_outside = outside, was_visible = visible;
  }
  std::printf("left the image %d times (lost by lost_after + 1 frames: %d), entered %d times (tracked by the "
              "3rd frame: %d)\n", left, lost_ok, entered, reacquired_ok);
  EXPECT_GE(left, 2);
  EXPECT_EQ(lost_ok, left);
  EXPECT_GE(entered, 2);  // the first serve, and each after one that left
  EXPECT_EQ(reacquired_ok, entered);
}

TEST(BallDetector, LearnsAStaticBallIntoTheBackground) {
  // A ball comes to rest on the table: reported at first (static, so it never starts a track),
  // gone once the background has learned it.
  const CameraModel cam = CameraModel::FromConfig(sim::CameraRig{}.ball_cameras[1]);
  sim::BallImageConfig ic;
  ic.draw_opponent = false;
  sim::BallCameraRenderer ren(cam, models::TableConfig{}, kBallRadius, ic, 3);
  BallDetector det(BallDetectorConfig{}, cam.width, cam.height);
  const Eigen::Vector3d rest(-0.6, 0.3, models::TableConfig{}.height + kBallRadius);
  bool early = false, late = false, ever_tracked = false;
  int last_seen = -1;
  for (int i = 0; i < 800; ++i) {
    const cv::Mat* img = nullptr;
    ASSERT_TRUE(ren.Render(0.005 * i, rest, Eigen::Vector3d::Zero(), i >= 10, nullptr, nullptr, &img));
    BallDetection d[8];
    const int n = det.Detect(*img, d, 8);
    bool near = false;
    for (int k = 0; k < n; ++k) near |= (d[k].pixel - ren.last_ball().centre_px).norm() < 2.0;
    if (i == 12) early = near;
    if (i == 799) late = near;
    if (near) last_seen = i;
    ever_tracked |= det.tracking();
  }
  std::printf("resting ball last reported %.2f s after it appeared\n", 0.005 * (last_seen - 10));
  EXPECT_TRUE(early);
  EXPECT_FALSE(late);
  EXPECT_FALSE(ever_tracked);
}

TEST(BallDetector, NoAllocationPerFrame) {
  Rig rig;
  const auto frames = sim::ServedFlights(2, 5);
  long allocations = 0;
  int calls = 0, full = 0;
  for (std::size_t i = 0; i < frames.size(); ++i) {
    const auto& f = frames[i];
    for (int c = 0; c < 4; ++c) {
      const cv::Mat* img = nullptr;
      ASSERT_TRUE(rig.renderers[c]->Render(f.t, f.pos, f.vel, true, &f.figure, &f.racket, &img));
      BallDetection d[8];
      if (i % 7 == 3) rig.detectors[c]->Hint(rig.renderers[c]->last_ball().centre_px, 3.0);
      const long before = test_support::Allocations();
      rig.detectors[c]->Detect(*img, d, 8);
      if (i > 0) allocations += test_support::Allocations() - before, ++calls;
      full += rig.detectors[c]->searched_full_frame();
    }
  }
  EXPECT_EQ(allocations, 0);
  EXPECT_GT(full, 8);  // both modes ran
  EXPECT_GT(calls - full, 1000);
}

TEST(BallDetector, RejectsBadInput) {
  BallDetector det(BallDetectorConfig{}, 640, 480);
  BallDetection d[4];
  EXPECT_THROW(det.Detect(cv::Mat(480, 640, CV_8UC1, cv::Scalar(0)), d, 4), std::invalid_argument);
  EXPECT_THROW(det.Detect(cv::Mat(240, 320, CV_8UC3, cv::Scalar(0, 0, 0)), d, 4), std::invalid_argument);
  BallDetectorConfig bad;
  bad.acquire_step = 0;
  try {
    BallDetector b(bad, 640, 480);
    ADD_FAILURE() << "no exception";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("acquire_step"), std::string::npos);
  }
}

}  // namespace
}  // namespace ttbot::perception
