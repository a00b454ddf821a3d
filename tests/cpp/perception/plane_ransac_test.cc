// PlaneRansac against planes of known normal and offset: 40 % gross outliers with 1 mm noise on
// the inliers (the perception issue's acceptance case), exactness without noise, determinism for
// a seed, the adaptive iteration count, refusal of too few points, and zero allocations.
#include "perception/plane_ransac.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <stdexcept>
#include <vector>

#include "support/allocation_counter.h"

namespace ttbot::perception {
namespace {

struct Scene {
  Eigen::Vector3d normal;
  double offset;
  Eigen::Vector3d center;  ///< of the inlier patch
  std::vector<Eigen::Vector3d> points;
  std::vector<bool> is_inlier;
};

// `n` points: a fraction `outliers` uniform in a 0.4 m box around the plane patch, the rest on a
// disc of radius 0.08 m in the plane with Gaussian noise `sigma` along the normal.
Scene MakeScene(common::Rng* rng, int n, double outliers, double sigma) {
  Scene s;
  s.normal = Eigen::Vector3d(rng->Normal(), rng->Normal(), rng->Normal()).normalized();
  const Eigen::Vector3d center(rng->Uniform(1.4, 2.4), rng->Uniform(-0.9, 0.9), rng->Uniform(0.6, 1.6));
  s.offset = s.normal.dot(center);
  s.center = center;
  const Eigen::Vector3d u = s.normal.unitOrthogonal(), v = s.normal.cross(u);
  for (int k = 0; k < n; ++k) {
    const bool out = k < static_cast<int>(std::round(outliers * n));
    Eigen::Vector3d p;
    if (out) {
      p = center + Eigen::Vector3d(rng->Uniform(-0.2, 0.2), rng->Uniform(-0.2, 0.2), rng->Uniform(-0.2, 0.2));
    } else {
      const double r = 0.08 * std::sqrt(rng->Uniform01()), a = rng->Uniform(0, 2 * M_PI);
      p = center + r * std::cos(a) * u + r * std::sin(a) * v + rng->Normal(0.0, sigma) * s.normal;
    }
    s.points.push_back(p);
    s.is_inlier.push_back(!out);
  }
  return s;
}

double AngleDeg(const Eigen::Vector3d& a, const Eigen::Vector3d& b) {
  return std::acos(std::min(1.0, std::abs(a.normalized().dot(b.normalized())))) * 180.0 / M_PI;
}

// Distance of the true patch centre from the fitted plane: the offset error where the points are
// (d itself, measured at the world origin ~2.5 m away, mixes in the normal's error).
double OffsetErrorAtPatch(const PlaneFit& fit, const Scene& s) { return fit.normal.dot(s.center) - fit.offset; }

TEST(PlaneRansac, RecoversPlaneWithFortyPercentOutliers) {
  common::Rng rng(7);
  PlaneRansac ransac;  // default threshold 3 mm = 3 sigma
  double worst_angle = 0, worst_offset = 0;
  for (int trial = 0; trial < 50; ++trial) {
    const Scene s = MakeScene(&rng, 200, 0.4, 0.001);
    PlaneFit fit;
    ASSERT_TRUE(ransac.Fit(s.points.data(), static_cast<int>(s.points.size()), &rng, &fit));
    worst_angle = std::max(worst_angle, AngleDeg(fit.normal, s.normal));
    worst_offset = std::max(worst_offset, std::abs(OffsetErrorAtPatch(fit, s)));
    // Nearly all true inliers kept (3 sigma), and few outliers admitted.
    int kept = 0, wrong = 0;
    for (std::size_t k = 0; k < s.points.size(); ++k) {
      kept += s.is_inlier[k] && ransac.inlier(static_cast<int>(k));
      wrong += !s.is_inlier[k] && ransac.inlier(static_cast<int>(k));
    }
    EXPECT_GE(kept, 110);  // of 120
    EXPECT_LE(wrong, 10);  // of 80 in a 0.4 m box, ~3 % fall within ±3 mm
  }
  std::printf("40%% outliers, 1 mm noise, 50 planes: worst normal error %.3f deg, worst offset error %.3f mm\n",
              worst_angle, 1e3 * worst_offset);
  EXPECT_LE(worst_angle, 1.0);
  EXPECT_LE(worst_offset, 0.001);
}

TEST(PlaneRansac, ExactWithoutNoiseAndDeterministicForASeed) {
  common::Rng scene_rng(3);
  const Scene s = MakeScene(&scene_rng, 150, 0.4, 0.0);
  PlaneRansacConfig tight;  // no outlier falls within a micrometre of the plane
  tight.inlier_distance = 1e-6;
  PlaneRansac ransac(tight);
  common::Rng a(11), b(11);
  PlaneFit fa, fb;
  ASSERT_TRUE(ransac.Fit(s.points.data(), 150, &a, &fa));
  ASSERT_TRUE(ransac.Fit(s.points.data(), 150, &b, &fb));
  EXPECT_LE(AngleDeg(fa.normal, s.normal), 1e-6);
  EXPECT_LE(std::abs(OffsetErrorAtPatch(fa, s)), 1e-9);
  EXPECT_EQ(fa.normal, fb.normal);
  EXPECT_EQ(fa.offset, fb.offset);
  EXPECT_EQ(fa.iterations, fb.iterations);
  for (int k = 0; k < 150; ++k) EXPECT_EQ(ransac.inlier(k), s.is_inlier[k]) << k;
  EXPECT_EQ(fa.inliers, 90);
}

TEST(PlaneRansac, IterationCountAdaptsToTheInlierRatio) {
  PlaneRansacConfig config;
  config.max_iterations = 100000;
  PlaneRansac ransac(config);
  common::Rng rng(5);
  // All inliers: the minimum. 70 % outliers: log(0.001)/log(1 - 0.3^3) ≈ 253 at least.
  const Scene clean = MakeScene(&rng, 200, 0.0, 0.0005);
  const Scene dirty = MakeScene(&rng, 200, 0.7, 0.0005);
  PlaneFit f_clean, f_dirty;
  ASSERT_TRUE(ransac.Fit(clean.points.data(), 200, &rng, &f_clean));
  ASSERT_TRUE(ransac.Fit(dirty.points.data(), 200, &rng, &f_dirty));
  EXPECT_EQ(f_clean.iterations, config.min_iterations);
  const double w = static_cast<double>(f_dirty.inliers) / 200;
  const int expected = static_cast<int>(std::ceil(std::log(1 - config.confidence) / std::log(1 - w * w * w)));
  std::printf("70%% outliers: %d hypotheses (formula at the final ratio: %d)\n", f_dirty.iterations, expected);
  // The count is set by the best sample's ratio, which differs from the final one by the few
  // outliers near the plane.
  EXPECT_GE(f_dirty.iterations, 0.8 * expected);
  EXPECT_LE(f_dirty.iterations, 3 * expected);
  EXPECT_LE(AngleDeg(f_dirty.normal, dirty.normal), 1.0);
}

TEST(PlaneRansac, RefusesTooFewOrCollinearPointsAndBadConfig) {
  PlaneRansac ransac;
  common::Rng rng(1);
  PlaneFit fit;
  std::vector<Eigen::Vector3d> line;
  for (int k = 0; k < 30; ++k) line.emplace_back(0.01 * k, 0.02 * k, 1.0);
  EXPECT_FALSE(ransac.Fit(line.data(), 30, &rng, &fit));
  EXPECT_FALSE(fit.ok);
  EXPECT_FALSE(ransac.Fit(line.data(), 4, &rng, &fit));
  PlaneRansacConfig bad;
  bad.confidence = 1.0;
  EXPECT_THROW(PlaneRansac{bad}, std::invalid_argument);
  bad = {};
  bad.max_iterations = 5;
  EXPECT_THROW(PlaneRansac{bad}, std::invalid_argument);
}

TEST(PlaneRansac, AllocatesNothing) {
  common::Rng rng(2);
  const Scene s = MakeScene(&rng, 300, 0.4, 0.001);
  PlaneRansac ransac;
  PlaneFit fit;
  const long before = test_support::Allocations();
  for (int k = 0; k < 20; ++k) ransac.Fit(s.points.data(), 300, &rng, &fit);
  EXPECT_EQ(test_support::Allocations() - before, 0);
  EXPECT_TRUE(fit.ok);
}

}  // namespace
}  // namespace ttbot::perception
