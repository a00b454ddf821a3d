// The ball camera renderer against what it must show: the ball's coverage centroid at the
// projected centre (with and without lens distortion, blurred or not), the blur streak as long
// as the image motion over the exposure, the frame restored to the background when the moving
// parts are gone, the table hiding a ball under it, dropped frames and a dead camera as
// configured, the world's faults (a frozen camera bit for bit, bursts of exactly 10 frames,
// ball-coloured false blobs in ~5 % of frames), and no heap allocation per frame.
#include "sim/imaging/ball_camera_renderer.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>

#include "common/random.h"
#include "sim/world/camera_rig.h"
#include "support/allocation_counter.h"

namespace ttbot::sim {
namespace {

constexpr double kBallRadius = 0.02;

BallImageConfig Clean() {
  BallImageConfig c;
  c.noise_sigma = 0;
  c.gain_drift_per_sqrt_s = 0;
  return c;
}

// Moments of the ball's coverage c in a noise-free, unshaded frame: each pixel reads
// f = c·ball + (1 − c)·bg over the known background, so c is the least-squares solution of
// f − bg = c (ball − bg) over the three channels, whatever the background is.
struct Moments {
  double sum = 0, x = 0, y = 0, extent_along = 0;
};
Moments BallMoments(const cv::Mat& frame, const cv::Mat& background, const Bgr& ball, const Eigen::Vector2d& around,
                    int half, const Eigen::Vector2d& axis = Eigen::Vector2d::UnitX()) {
  Moments m;
  double lo = 1e9, hi = -1e9;
  for (int y = std::max(0, static_cast<int>(around.y()) - half); y <= std::min(frame.rows - 1, static_cast<int>(around.y()) + half); ++y)
    for (int x = std::max(0, static_cast<int>(around.x()) - half); x <= std::min(frame.cols - 1, static_cast<int>(around.x()) + half); ++x) {
      const cv::Vec3b f = frame.at<cv::Vec3b>(y, x), b = background.at<cv::Vec3b>(y, x);
      double num = 0, den = 0;
      for (int k = 0; k < 3; ++k) num += (f[k] - b[k]) * (ball[k] - b[k]), den += (ball[k] - b[k]) * (ball[k] - b[k]);
      const double c = den > 0 ? num / den : 0.0;
      if (c <= 0.002) continue;
      m.sum += c, m.x += c * x, m.y += c * y;
      const double along = Eigen::Vector2d(x, y).dot(axis);
      lo = std::min(lo, along), hi = std::max(hi, along);
    }
  m.x /= m.sum, m.y /= m.sum;
  m.extent_along = hi - lo + 1;
  return m;
}

TEST(BallCameraRenderer, BallCentroidIsTheProjectedCentre) {
  // Shading off (ambient 1), so that a pixel's colour tells its coverage exactly.
  for (const bool lens : {false, true}) {
    const auto cfg = sim::CameraRig{}.ball_cameras[2];
    const perception::CameraModel cam =
        perception::CameraModel::FromConfig(cfg, lens ? std::array<double, 5>{-0.21, 0.06, 8e-4, -5e-4, -0.01}
                                                      : std::array<double, 5>{0, 0, 0, 0, 0});
    BallImageConfig c = Clean();
    c.ambient = 1.0, c.diffuse = 0.0;
    c.draw_opponent = false;
    BallCameraRenderer r(cam, models::TableConfig{}, kBallRadius, c, 1);
    common::Rng rng(3);
    double worst = 0;
    int n = 0;
    for (int i = 0; i < 200; ++i) {
      const Eigen::Vector3d p(rng.Uniform(-1.2, 0.2), rng.Uniform(-0.6, 0.6), rng.Uniform(0.8, 1.1));
      const Eigen::Vector3d v(rng.Uniform(-8, 8), rng.Uniform(-3, 3), rng.Uniform(-3, 3));
      const cv::Mat* img = nullptr;
      ASSERT_TRUE(r.Render(0.005 * i, p, v, true, nullptr, nullptr, &img));
      Eigen::Vector2d truth;
      ASSERT_TRUE(cam.Project(p, &truth));
      if (!cam.InImage(truth, 20) || r.last_ball().visible_fraction < 1) continue;
      const Moments m = BallMoments(*img, r.static_scene(), c.ball_bgr, truth, 12);
      const double e = (Eigen::Vector2d(m.x, m.y) - truth).norm();
      if (e > 0.08) std::printf("  p %.3f %.3f %.3f v %.1f %.1f %.1f: error %.3f px\n", p.x(), p.y(), p.z(), v.x(), v.y(), v.z(), e);
      worst = std::max(worst, e);
      ++n;
    }
    std::printf("%s: %d frames, worst centroid error %.4f px\n", lens ? "distorted lens" : "pinhole", n, worst);
    EXPECT_GE(n, 100);
    // The disc approximation of the projected sphere and 4x4 supersampling: a few hundredths.
    EXPECT_LE(worst, 0.05);
  }
}

TEST(BallCameraRenderer, BlurStreakSpansTheExposure) {
  const auto cfg = sim::CameraRig{}.ball_cameras[0];
  const perception::CameraModel cam = perception::CameraModel::FromConfig(cfg);
  BallImageConfig c = Clean();
  c.draw_opponent = false;
  c.exposure_s = 0.004;
  c.ambient = 1.0, c.diffuse = 0.0;
  BallCameraRenderer r(cam, models::TableConfig{}, kBallRadius, c, 1);
  const Eigen::Vector3d p(-0.3, 0.1, 1.0), v(0, -20, 0);
  const cv::Mat* img = nullptr;
  ASSERT_TRUE(r.Render(0.0, p, v, true, nullptr, nullptr, &img));
  Eigen::Vector2d a, b, centre;
  cam.Project(p - 0.002 * v, &a), cam.Project(p + 0.002 * v, &b), cam.Project(p, &centre);
  const Eigen::Vector2d axis = (b - a).normalized();
  const Moments m = BallMoments(*img, r.static_scene(), c.ball_bgr, centre, 25, axis);
  const double expected = (b - a).norm() + 2 * r.last_ball().radius_px;
  std::printf("streak %.2f px along the motion, expected %.2f px (blur %.2f px)\n", m.extent_along, expected,
              (b - a).norm());
  EXPECT_NEAR(m.extent_along, expected, 1.5);
  EXPECT_GT((b - a).norm(), 10.0);  // the test means something
}

TEST(BallCameraRenderer, RestoresTheBackgroundAndHidesTheBallUnderTheTable) {
  const auto cfg = sim::CameraRig{}.ball_cameras[0];
  const perception::CameraModel cam = perception::CameraModel::FromConfig(cfg);
  BallCameraRenderer r(cam, models::TableConfig{}, kBallRadius, Clean(), 1);
  sim::RacketState racket;
  racket.center = Eigen::Vector3d(2.0, -0.3, 1.0);
  const OpponentFigure figure = PoseOpponentFigure(racket, models::RacketGeometry{});
  const cv::Mat* img = nullptr;
  ASSERT_TRUE(r.Render(0.0, Eigen::Vector3d(0.5, 0.0, 1.0), Eigen::Vector3d(-5, 0, 0), true, &figure, &racket, &img));
  EXPECT_GT(cv::norm(*img, r.static_scene(), cv::NORM_L1), 1e4);  // figure and ball drawn
  ASSERT_TRUE(r.Render(0.005, Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero(), false, nullptr, nullptr, &img));
  EXPECT_EQ(cv::norm(*img, r.static_scene(), cv::NORM_INF), 0.0);
  // A ball just under the table top's centre: hidden from a camera above.
  ASSERT_TRUE(r.Render(0.01, Eigen::Vector3d(-0.3, 0.0, 0.7), Eigen::Vector3d::Zero(), true, nullptr, nullptr, &img));
  EXPECT_FALSE(r.last_ball().visible_fraction > 0);
  EXPECT_EQ(cv::norm(*img, r.static_scene(), cv::NORM_INF), 0.0);
}

TEST(BallCameraRenderer, DroppedFramesAndDeadCamera) {
  const perception::CameraModel cam = perception::CameraModel::FromConfig(sim::CameraRig{}.ball_cameras[1]);
  BallImageConfig c;
  c.frame_drop_probability = 0.1;
  c.dead_after_s = 8.0;
  BallCameraRenderer r(cam, models::TableConfig{}, kBallRadius, c, 5);
  int delivered = 0, after_death = 0;
  const int n = 2000;
  for (int i = 0; i < n; ++i) {
    const cv::Mat* img = nullptr;
    const double t = 0.005 * i;  // 10 s
    const bool ok = r.Render(t, Eigen::Vector3d(0, 0, 1), Eigen::Vector3d::Zero(), true, nullptr, nullptr, &img);
    EXPECT_EQ(ok, img != nullptr);
    if (t < 8.0) delivered += ok;
    else after_death += ok;
  }
  const int alive = 1600;
  const double rate = 1.0 - static_cast<double>(delivered) / alive;
  std::printf("dropped %.3f of %d frames (configured 0.1); %d frames after death\n", rate, alive, after_death);
  EXPECT_NEAR(rate, 0.1, 3 * std::sqrt(0.1 * 0.9 / alive));
  EXPECT_EQ(after_death, 0);
  EXPECT_EQ(r.frames_dropped(), alive - delivered);
  BallImageConfig bad;
  bad.supersample = 0;
  EXPECT_THROW(BallCameraRenderer(cam, models::TableConfig{}, kBallRadius, bad, 1), std::invalid_argument);
}

// The world's faults in the image mode (imaging/camera_fault_state.h).
TEST(BallCameraRenderer, FrozenCameraRepeatsItsLastFrameBitForBit) {
  const perception::CameraModel cam = perception::CameraModel::FromConfig(sim::CameraRig{}.ball_cameras[0]);
  CameraFaultsConfig f;
  f.frozen_ball_cameras = {0};
  f.frozen_from_s = 0.1;
  BallCameraRenderer frozen(cam, models::TableConfig{}, kBallRadius, BallImageConfig{}, 4, BallCameraFaultPlan(f, 0, 200), 1);
  BallCameraRenderer live(cam, models::TableConfig{}, kBallRadius, BallImageConfig{}, 4);
  cv::Mat last;
  int repeated = 0;
  double live_change = 0;
  for (int i = 0; i < 60; ++i) {
    const double t = 0.005 * i;
    const Eigen::Vector3d p(-1.0 + 4.0 * t, 0.0, 1.0), v(4.0, 0.0, 0.0);
    const cv::Mat *img = nullptr, *live_img = nullptr;
    ASSERT_TRUE(frozen.Render(t, p, v, true, nullptr, nullptr, &img));
    ASSERT_TRUE(live.Render(t, p, v, true, nullptr, nullptr, &live_img));
    if (t < 0.1 - 1e-9) {
      last = img->clone();
      continue;
    }
    EXPECT_EQ(cv::norm(*img, last, cv::NORM_INF), 0.0) << t;
    live_change = std::max(live_change, cv::norm(*live_img, last, cv::NORM_INF));
    ++repeated;
  }
  EXPECT_EQ(repeated, 40);
  EXPECT_GT(live_change, 50.0);  // the ball moved on: a live camera's frames are not the frozen one
}

TEST(BallCameraRenderer, BurstsDropExactlyTenConsecutiveFrames) {
  const perception::CameraModel cam = perception::CameraModel::FromConfig(sim::CameraRig{}.ball_cameras[3]);
  CameraFaultsConfig f;
  f.drop_burst_interval_s = 0.5;
  BallImageConfig c;
  c.frame_drop_probability = 0.0;  // only the bursts
  BallCameraRenderer r(cam, models::TableConfig{}, kBallRadius, c, 4, BallCameraFaultPlan(f, 3, 200), 2);
  int run = 0, bursts = 0;
  for (int i = 0; i < 4000; ++i) {
    const cv::Mat* img = nullptr;
    if (!r.Render(0.005 * i, Eigen::Vector3d(0, 0, 1), Eigen::Vector3d::Zero(), true, nullptr, nullptr, &img)) {
      ++run;
    } else if (run > 0) {
      ASSERT_EQ(run, 10);
      ++bursts, run = 0;
    }
  }
  std::printf("%d bursts of 10 frames in 20 s (configured one per 0.5 s)\n", bursts);
  const double p = 1.0 / 100.0, expected = p * 4000 / (1 + 11 * p);
  EXPECT_NEAR(bursts, expected, 4 * std::sqrt(expected));
}

TEST(BallCameraRenderer, FalseBlobsAreBallColouredInFivePercentOfFrames) {
  const perception::CameraModel cam = perception::CameraModel::FromConfig(sim::CameraRig{}.ball_cameras[2]);
  BallImageConfig c;
  c.static_distractors = 0;
  c.moving_distractors = false;
  CameraFaultsConfig f;
  f.false_blob_probability = 0.05;
  BallCameraRenderer r(cam, models::TableConfig{}, kBallRadius, c, 4, BallCameraFaultPlan(f, 2, 200), 6);
  // A blob pixel: ball-orange (ITTF orange, shaded) where the static scene is not.
  auto orange_pixels = [&](const cv::Mat& img) {
    int n = 0;
    for (int y = 0; y < img.rows; ++y)
      for (int x = 0; x < img.cols; ++x) {
        const cv::Vec3b p = img.at<cv::Vec3b>(y, x), s = r.static_scene().at<cv::Vec3b>(y, x);
        const int diff = std::abs(p[0] - s[0]) + std::abs(p[1] - s[1]) + std::abs(p[2] - s[2]);
        n += diff > 60 && p[2] > p[1] + 40 && p[2] > p[0] + 80;
      }
    return n;
  };
  const int n = 2500;
  int with_blob = 0, agree = 0;
  for (int i = 0; i < n; ++i) {
    const cv::Mat* img = nullptr;
    ASSERT_TRUE(r.Render(0.005 * i, Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero(), false, nullptr, nullptr, &img));
    const bool seen = orange_pixels(*img) > 0;
    with_blob += seen;
    agree += seen == !r.last_false_blob().empty();
  }
  const double rate = static_cast<double>(with_blob) / n, sd = std::sqrt(0.05 * 0.95 / n);
  std::printf("ball-coloured blobs in %.4f of %d frames (configured 0.05 +- %.4f)\n", rate, n, sd);
  EXPECT_NEAR(rate, 0.05, 4 * sd);
  EXPECT_EQ(agree, n);  // and only in the frames the fault drew one into (the last one is restored)
  EXPECT_EQ(r.faults().false_blobs(), with_blob);
}

TEST(BallCameraRenderer, NoAllocationPerFrame) {
  const perception::CameraModel cam = perception::CameraModel::FromConfig(sim::CameraRig{}.ball_cameras[0]);
  CameraFaultsConfig f;  // and with faults: blobs, bursts and a freeze late in the run
  f.false_blob_probability = 0.3;
  f.drop_burst_interval_s = 0.1;
  f.frozen_ball_cameras = {0};
  f.frozen_from_s = 0.4;
  for (const bool faulty : {false, true}) {
    BallCameraRenderer r(cam, models::TableConfig{}, kBallRadius, BallImageConfig{}, 9,
                         faulty ? BallCameraFaultPlan(f, 0, 200) : CameraFaultPlan{}, 3);
    sim::RacketState racket;
    const cv::Mat* img = nullptr;
    auto frame = [&](int i) {
      const double t = 0.005 * i;
      racket.center = Eigen::Vector3d(2.0, -0.3 + 0.3 * std::sin(t), 1.0);
      const OpponentFigure figure = PoseOpponentFigure(racket, models::RacketGeometry{});
      r.Render(t, Eigen::Vector3d(1.5 - 6 * t, 0.1, 1.0), Eigen::Vector3d(-6, 0, 0), true, &figure, &racket, &img);
    };
    frame(0);
    const long before = test_support::Allocations();
    for (int i = 1; i < 100; ++i) frame(i);
    EXPECT_EQ(test_support::Allocations() - before, 0) << faulty;
    if (faulty) EXPECT_GT(r.faults().false_blobs() + r.faults().burst_frames_dropped(), 0);
  }
}

}  // namespace
}  // namespace ttbot::sim
