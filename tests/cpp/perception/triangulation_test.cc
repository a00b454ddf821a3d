// Camera model and triangulation against synthetic observations of known points: exact without
// noise (with and without lens distortion), a wrong view gated out, and the error with pixel noise.
#include "perception/triangulation.h"

#include <gtest/gtest.h>

#include <cstdio>
#include <random>
#include <vector>

#include "sim/world/camera_rig.h"
#include "support/allocation_counter.h"

namespace ttbot::perception {
namespace {

constexpr std::array<double, 5> kLens = {-0.21, 0.06, 8e-4, -5e-4, -0.01};

std::vector<CameraModel> BallCameras(const std::array<double, 5>& distortion) {
  std::vector<CameraModel> cams;
  for (const auto& c : sim::CameraRig{}.ball_cameras) cams.push_back(CameraModel::FromConfig(c, distortion));
  return cams;
}

Eigen::Vector3d RandomPoint(std::mt19937* rng) {
  std::uniform_real_distribution<double> x(-1.6, 1.6), y(-0.8, 0.8), z(0.8, 1.5);
  return {x(*rng), y(*rng), z(*rng)};
}

int Observe(const std::vector<CameraModel>& cams, const Eigen::Vector3d& X, double noise_px, std::mt19937* rng,
            Observation* obs) {
  std::normal_distribution<double> n(0.0, noise_px);
  int k = 0;
  for (int i = 0; i < static_cast<int>(cams.size()); ++i) {
    Eigen::Vector2d p;
    if (!cams[i].Project(X, &p) || !cams[i].InImage(p, 2.0)) continue;
    obs[k].camera = i;
    obs[k].pixel = p + Eigen::Vector2d(n(*rng), n(*rng));
    ++k;
  }
  return k;
}

TEST(CameraModel, LooksAtItsTargetAndUndistortInvertsDistort) {
  const sim::CameraRig rig;
  for (const auto& c : rig.ball_cameras) {
    const CameraModel m = CameraModel::FromConfig(c, kLens);
    Eigen::Vector2d p;
    ASSERT_TRUE(m.Project(Eigen::Vector3d(c.target.data()), &p));
    EXPECT_NEAR(p.x(), m.cx, 1e-9);
    EXPECT_NEAR(p.y(), m.cy, 1e-9);
    EXPECT_NEAR((m.Center() - Eigen::Vector3d(c.position.data())).norm(), 0.0, 1e-12);
    // A point above the target appears above the image centre (image y grows downwards).
    ASSERT_TRUE(m.Project(Eigen::Vector3d(c.target.data()) + Eigen::Vector3d(0, 0, 0.1), &p));
    EXPECT_LT(p.y(), m.cy);
  }
  const CameraModel m = CameraModel::FromConfig(rig.ball_cameras[0], kLens);
  double worst = 0;
  for (double x = -0.6; x <= 0.6; x += 0.05)
    for (double y = -0.45; y <= 0.45; y += 0.05) {
      const Eigen::Vector2d n(x, y), d = m.Distort(n);
      const Eigen::Vector2d back = m.Undistort(Eigen::Vector2d(m.fx * d.x() + m.cx, m.fy * d.y() + m.cy));
      worst = std::max(worst, (back - n).norm());
    }
  EXPECT_LE(worst, 1e-10);
}

TEST(Triangulation, ExactOnNoiseFreeObservations) {
  for (const bool lens : {false, true}) {
    const auto cams = BallCameras(lens ? kLens : std::array<double, 5>{0, 0, 0, 0, 0});
    const Triangulator tri(cams.data(), static_cast<int>(cams.size()));
    std::mt19937 rng(1);
    double worst = 0;
    int solved = 0;
    for (int i = 0; i < 200; ++i) {
      const Eigen::Vector3d X = RandomPoint(&rng);
      Observation obs[8];
      const int n = Observe(cams, X, 0.0, &rng, obs);
      if (n < 2) continue;
      TriangulationResult r;
      ASSERT_TRUE(tri.Solve(obs, n, &r));
      EXPECT_EQ(r.views, n);
      worst = std::max(worst, (r.point - X).norm());
      ++solved;
    }
    std::printf("%s: %d points, worst error %.2e m\n", lens ? "distorted lens" : "pinhole", solved, worst);
    EXPECT_GE(solved, 150);
    EXPECT_LE(worst, 1e-9);
  }
}

TEST(Triangulation, GatesAWrongViewAndKeepsTheRest) {
  const auto cams = BallCameras(kLens);
  const Triangulator tri(cams.data(), static_cast<int>(cams.size()));
  std::mt19937 rng(2);
  int tested = 0;
  for (int i = 0; i < 100; ++i) {
    const Eigen::Vector3d X = RandomPoint(&rng);
    Observation obs[8];
    const int n = Observe(cams, X, 0.0, &rng, obs);
    if (n < 3) continue;
    obs[1].pixel += Eigen::Vector2d(25.0, -18.0);  // a distractor in one view
    TriangulationResult r;
    ASSERT_TRUE(tri.Solve(obs, n, &r));
    EXPECT_FALSE(r.inlier[1]);
    EXPECT_EQ(r.views, n - 1);
    EXPECT_LE((r.point - X).norm(), 1e-9);
    ++tested;
  }
  EXPECT_GE(tested, 30);
  // Three views, one wrong (a camera dead leaves three): the two good ones still give the point.
  int three = 0;
  for (int i = 0; i < 300 && three < 20; ++i) {
    const Eigen::Vector3d X = RandomPoint(&rng);
    Observation obs[8];
    int n = Observe(cams, X, 0.0, &rng, obs);
    if (n < 3) continue;
    n = 3;
    obs[2].pixel += Eigen::Vector2d(-20.0, 22.0);
    TriangulationResult r;
    ASSERT_TRUE(tri.Solve(obs, n, &r));
    EXPECT_FALSE(r.inlier[2]);
    EXPECT_LE((r.point - X).norm(), 1e-9);
    ++three;
  }
  EXPECT_EQ(three, 20);
  // Two views that disagree cannot both be kept: no point.
  Observation two[2] = {{0, {300, 200}}, {1, {100, 400}}};
  TriangulationResult r;
  EXPECT_FALSE(tri.Solve(two, 2, &r));
}

TEST(Triangulation, PixelNoiseGivesMillimetres) {
  const auto cams = BallCameras(kLens);
  const Triangulator tri(cams.data(), static_cast<int>(cams.size()));
  std::mt19937 rng(3);
  double sum2 = 0;
  int n_points = 0;
  const long before = ttbot::test_support::Allocations();
  for (int i = 0; i < 2000; ++i) {
    const Eigen::Vector3d X = RandomPoint(&rng);
    Observation obs[8];
    const int n = Observe(cams, X, 0.3, &rng, obs);
    TriangulationResult r;
    if (n < 2 || !tri.Solve(obs, n, &r)) continue;
    sum2 += (r.point - X).squaredNorm();
    ++n_points;
  }
  EXPECT_EQ(ttbot::test_support::Allocations() - before, 0);
  const double rms = std::sqrt(sum2 / n_points);
  std::printf("0.3 px noise: %d points, 3D RMS error %.2f mm\n", n_points, 1e3 * rms);
  EXPECT_LE(rms, 3e-3);
}

}  // namespace
}  // namespace ttbot::perception
