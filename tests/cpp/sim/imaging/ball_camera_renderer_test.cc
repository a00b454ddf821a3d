// The ball camera renderer against what it must show: the ball's coverage centroid at the
// projected centre (with and without lens distortion, blurred or not), the blur streak as long
// as the image motion over the exposure, the frame restored to the background when the moving
// parts are gone, the table hiding a ball under it, dropped frames and a dead camera as
// configured, and no heap allocation per frame.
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

TEST(BallCameraRenderer, NoAllocationPerFrame) {
  const perception::CameraModel cam = perception::CameraModel::FromConfig(sim::CameraRig{}.ball_cameras[0]);
  BallCameraRenderer r(cam, models::TableConfig{}, kBallRadius, BallImageConfig{}, 9);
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
  EXPECT_EQ(test_support::Allocations() - before, 0);
}

}  // namespace
}  // namespace ttbot::sim
