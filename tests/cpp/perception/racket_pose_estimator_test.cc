// RacketStereo and RacketPoseEstimator against synthetic racket masks of the three opponent
// cameras (sim::CameraRig, with lens distortion): the blade disc of the true pose projected and
// filled, with boundary noise and false pixels. Figures are the perception issue's acceptance
// figures (median centre error ≤ 1 cm, median normal error ≤ 5°), nominal, with one camera
// edge-on, and with one view invalid; the velocity filter on a constant-velocity motion; a wrong
// view detected; zero allocations per frame set.
#include "perception/racket_pose_estimator.h"

#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <cstdio>
#include <functional>
#include <vector>

#include "sim/imaging/racket_disc_mask.h"
#include "sim/world/camera_rig.h"
#include "support/allocation_counter.h"

namespace ttbot::perception {
namespace {

constexpr std::array<double, 5> kLens = {-0.21, 0.06, 8e-4, -5e-4, -0.01};
constexpr double kRadius = 0.076;

std::vector<CameraModel> OpponentCameras() {
  std::vector<CameraModel> cams;
  for (const auto& c : sim::CameraRig{}.opponent_cameras) cams.push_back(CameraModel::FromConfig(c, kLens));
  return cams;
}

struct Pose {
  Eigen::Vector3d center, normal;
};

Eigen::Vector3d RandomCenter(common::Rng* rng) {
  return {rng->Uniform(1.4, 2.4), rng->Uniform(-0.9, 0.9), rng->Uniform(0.6, 1.6)};
}

// Normal towards −x, tilted up to 40° about a random axis.
Pose RandomPose(common::Rng* rng) {
  const double tilt = 40.0 * M_PI / 180.0 * std::sqrt(rng->Uniform01()), dir = rng->Uniform(0, 2 * M_PI);
  const Eigen::Vector3d axis(0, std::cos(dir), std::sin(dir));
  return {RandomCenter(rng), Eigen::AngleAxisd(tilt, axis) * -Eigen::Vector3d::UnitX()};
}

// A pose whose plane holds camera k's centre (k sees the blade edge-on), turned within that
// constraint to face the other cameras as well as the rig allows, ±10°.
Pose EdgeOnPose(const std::vector<CameraModel>& cams, int k, common::Rng* rng, double* others_deg) {
  const Eigen::Vector3d c = RandomCenter(rng), dk = (cams[k].Center() - c).normalized();
  const Eigen::Vector3d e1 = dk.unitOrthogonal(), e2 = dk.cross(e1);
  double best = -1, best_phi = 0;
  for (int s = 0; s < 360; ++s) {
    const double phi = M_PI * s / 360;
    const Eigen::Vector3d n = std::cos(phi) * e1 + std::sin(phi) * e2;
    double worst = 1;
    for (int j = 0; j < static_cast<int>(cams.size()); ++j)
      if (j != k) worst = std::min(worst, std::abs(n.dot((cams[j].Center() - c).normalized())));
    if (worst > best) best = worst, best_phi = phi;
  }
  const double phi = best_phi + rng->Uniform(-10, 10) * M_PI / 180;
  Eigen::Vector3d n = std::cos(phi) * e1 + std::sin(phi) * e2;
  if (n.x() > 0) n = -n;
  *others_deg = std::asin(best) * 180 / M_PI;
  return {c, n};
}

sim::RacketDiscMaskOptions NoisyMask() {
  sim::RacketDiscMaskOptions o;
  o.radius = kRadius;
  o.vertex_noise_px = 0.3;
  o.boundary_flip = 0.05;
  o.false_pixels = 4;
  return o;
}

struct Frame {
  std::array<cv::Mat, 3> masks;
  std::array<RacketView, 3> views;
};

void Render(const std::vector<CameraModel>& cams, const Pose& pose, const sim::RacketDiscMaskOptions& o,
            common::Rng* rng, Frame* f) {
  for (int i = 0; i < 3; ++i) {
    RacketView& v = f->views[i];
    v.camera = i;
    v.valid = sim::RenderRacketDiscMask(cams[i], pose.center, pose.normal, o, rng, &f->masks[i], &v.window);
    v.mask = &f->masks[i];
  }
}

double AngleDeg(const Eigen::Vector3d& a, const Eigen::Vector3d& b) {
  return std::acos(std::clamp(a.normalized().dot(b.normalized()), -1.0, 1.0)) * 180 / M_PI;
}

double Median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  return v.empty() ? NAN : v[v.size() / 2];
}

TEST(RacketStereo, NoiseFreeRimPointsLieOnTheTrueRim) {
  const auto cams = OpponentCameras();
  const RacketStereo stereo(cams.data(), 3);
  common::Rng rng(1);
  sim::RacketDiscMaskOptions o;
  o.rim_vertices = 256;
  int total = 0, near = 0;
  for (int trial = 0; trial < 20; ++trial) {
    const Pose pose = RandomPose(&rng);
    Frame f;
    Render(cams, pose, o, &rng, &f);
    std::array<MaskSummary, 3>* sums = new std::array<MaskSummary, 3>;
    for (int i = 0; i < 3; ++i) stereo.Summarize(f.views[i], &(*sums)[i]);
    Eigen::Vector3d pts[128];
    for (int a = 0; a < 3; ++a)
      for (int b = a + 1; b < 3; ++b) {
        const int n = stereo.Match(f.views[a], (*sums)[a], f.views[b], (*sums)[b], pts, 128);
        EXPECT_GE(n, 30);
        for (int k = 0; k < n; ++k) {
          const Eigen::Vector3d d = pts[k] - pose.center;
          const double off_plane = std::abs(d.dot(pose.normal));
          const double off_rim = std::abs((d - d.dot(pose.normal) * pose.normal).norm() - kRadius);
          ++total;
          near += off_plane < 0.01 && off_rim < 0.006;
        }
      }
    delete sums;
  }
  std::printf("noise-free masks: %d of %d rim points within 1 cm of the plane and 6 mm of the rim\n", near, total);
  EXPECT_GE(near, 0.9 * total);
}

struct Stats {
  std::vector<double> center_cm, normal_deg;
  int frames = 0, ok = 0;
};

void RunTrials(const char* label, const std::vector<CameraModel>& cams, int trials,
         const std::function<Pose(common::Rng*, int)>& pose_of, int invalid_camera_cycle, Stats* st) {
  RacketPoseEstimator est(cams.data(), 3, RacketPoseConfig{}, 42);
  common::Rng rng(9);
  for (int trial = 0; trial < trials; ++trial) {
    const Pose pose = pose_of(&rng, trial);
    Frame f;
    Render(cams, pose, NoisyMask(), &rng, &f);
    if (invalid_camera_cycle) f.views[trial % 3].valid = false;
    RacketPoseEstimate e;
    ++st->frames;
    if (!est.Estimate(trial, f.views.data(), 3, &e)) continue;
    ++st->ok;
    st->center_cm.push_back(100 * (e.center - pose.center).norm());
    st->normal_deg.push_back(AngleDeg(e.normal, pose.normal));
  }
  std::printf("%-34s %3d/%3d frames solved, centre error median %.2f cm (p90 %.2f), normal error median %.2f deg (p90 %.2f)\n",
              label, st->ok, st->frames, Median(st->center_cm),
              [&] { auto v = st->center_cm; std::sort(v.begin(), v.end()); return v.empty() ? NAN : v[v.size() * 9 / 10]; }(),
              Median(st->normal_deg),
              [&] { auto v = st->normal_deg; std::sort(v.begin(), v.end()); return v.empty() ? NAN : v[v.size() * 9 / 10]; }());
}

TEST(RacketPoseEstimator, AcceptanceFiguresOnRandomStrokePoses) {
  const auto cams = OpponentCameras();
  Stats st;
  RunTrials("nominal (3 views)", cams, 200, [](common::Rng* r, int) { return RandomPose(r); }, 0, &st);
  EXPECT_GE(st.ok, 0.97 * st.frames);
  EXPECT_LE(Median(st.center_cm), 1.0);
  EXPECT_LE(Median(st.normal_deg), 5.0);
}

TEST(RacketPoseEstimator, AcceptanceFiguresWithOneViewInvalid) {
  const auto cams = OpponentCameras();
  Stats st;
  RunTrials("one view invalid (2 views)", cams, 150, [](common::Rng* r, int) { return RandomPose(r); }, 1, &st);
  EXPECT_GE(st.ok, 0.95 * st.frames);
  EXPECT_LE(Median(st.center_cm), 1.0);
  EXPECT_LE(Median(st.normal_deg), 5.0);
}

TEST(RacketPoseEstimator, AcceptanceFiguresWithOneCameraEdgeOn) {
  const auto cams = OpponentCameras();
  Stats st;
  std::vector<double> others;
  RunTrials("one camera edge-on", cams, 150,
      [&](common::Rng* r, int trial) {
        double deg = 0;
        const Pose p = EdgeOnPose(cams, trial % 3, r, &deg);
        others.push_back(deg);
        return p;
      },
      0, &st);
  std::printf("  (the other cameras then see the blade at %.1f deg from edge-on, median: the rig's views are close)\n",
              Median(others));
  EXPECT_GE(st.ok, 0.8 * st.frames);
  EXPECT_LE(Median(st.center_cm), 1.0);
  EXPECT_LE(Median(st.normal_deg), 5.0);
}

TEST(RacketPoseEstimator, NormalFacesTheRobotLikeTheOpponents) {
  const auto cams = OpponentCameras();
  RacketPoseEstimator est(cams.data(), 3, RacketPoseConfig{}, 1);
  common::Rng rng(4);
  for (int trial = 0; trial < 20; ++trial) {
    const Pose pose = RandomPose(&rng);
    Frame f;
    Render(cams, pose, NoisyMask(), &rng, &f);
    RacketPoseEstimate e;
    ASSERT_TRUE(est.Estimate(trial, f.views.data(), 3, &e));
    EXPECT_LT(e.normal.x(), 0.0);
    EXPECT_LE(AngleDeg(e.normal, pose.normal), 10.0);  // signed: not the opposite face
  }
}

TEST(RacketPoseEstimator, VelocityFilterConvergesOnConstantVelocity) {
  const auto cams = OpponentCameras();
  RacketPoseEstimator est(cams.data(), 3, RacketPoseConfig{}, 3);
  common::Rng rng(5);
  const Eigen::Vector3d c0(2.3, -0.4, 0.9), v(-1.5, 1.0, 0.6);
  const Eigen::Vector3d n = Eigen::AngleAxisd(0.3, Eigen::Vector3d::UnitZ()) * -Eigen::Vector3d::UnitX();
  std::vector<double> late;
  for (int k = 0; k < 40; ++k) {
    const double t = k / 60.0;
    Frame f;
    Render(cams, {c0 + t * v, n}, NoisyMask(), &rng, &f);
    RacketPoseEstimate e;
    ASSERT_TRUE(est.Estimate(t, f.views.data(), 3, &e)) << k;
    if (k >= 20) late.push_back((e.velocity - v).norm());
  }
  double rms = 0;
  for (double e : late) rms += e * e;
  rms = std::sqrt(rms / late.size());
  std::printf("constant velocity %.2f m/s: velocity error RMS over frames 20-39 %.3f m/s\n", v.norm(), rms);
  EXPECT_LE(rms, 0.25);
}

TEST(RacketPoseEstimator, WrongViewDisagreesAndReprojectionRepairsIt) {
  const auto cams = OpponentCameras();
  RacketPoseEstimator est(cams.data(), 3, RacketPoseConfig{}, 6);
  common::Rng rng(8);
  const Pose pose = RandomPose(&rng);
  Frame f;
  Render(cams, pose, NoisyMask(), &rng, &f);
  // Camera 1's tracker locked onto a racket-coloured thing 0.4 m away.
  ASSERT_TRUE(sim::RenderRacketDiscMask(cams[1], pose.center + Eigen::Vector3d(0, 0.4, -0.2), pose.normal,
                                            NoisyMask(), &rng, &f.masks[1], &f.views[1].window));
  RacketPoseEstimate e;
  ASSERT_TRUE(est.Estimate(0.0, f.views.data(), 3, &e));
  EXPECT_LE((e.center - pose.center).norm(), 0.02);
  EXPECT_EQ(e.camera_mask, 0b101);
  EXPECT_TRUE(est.ViewAgreed(0));
  EXPECT_FALSE(est.ViewAgreed(1));
  EXPECT_TRUE(est.ViewAgreed(2));
  Eigen::Vector2d repaired, truth;
  ASSERT_TRUE(est.ReprojectCenter(1, &repaired));
  ASSERT_TRUE(cams[1].Project(pose.center, &truth));
  EXPECT_LE((repaired - truth).norm(), 2.0);
}

TEST(RacketPoseEstimator, RejectsBadInputAndTooFewViews) {
  const auto cams = OpponentCameras();
  RacketPoseEstimator est(cams.data(), 3, RacketPoseConfig{}, 6);
  common::Rng rng(8);
  Frame f;
  Render(cams, RandomPose(&rng), NoisyMask(), &rng, &f);
  RacketPoseEstimate e;
  f.views[0].valid = f.views[1].valid = false;
  EXPECT_FALSE(est.Estimate(0.0, f.views.data(), 3, &e));
  EXPECT_FALSE(e.ok);
  f.views[0].valid = true;
  cv::Mat wrong(3, 3, CV_8U, cv::Scalar(0));
  f.views[0].mask = &wrong;
  EXPECT_THROW(est.Estimate(0.0, f.views.data(), 3, &e), std::invalid_argument);
  RacketPoseConfig bad;
  bad.min_area_ratio = 3.0;
  EXPECT_THROW(RacketPoseEstimator(cams.data(), 3, bad, 1), std::invalid_argument);
}

TEST(RacketPoseEstimator, AllocatesNothingPerFrameSet) {
  const auto cams = OpponentCameras();
  RacketPoseEstimator est(cams.data(), 3, RacketPoseConfig{}, 6);
  common::Rng rng(8);
  std::vector<Frame> frames(10);
  for (auto& f : frames) Render(cams, RandomPose(&rng), NoisyMask(), &rng, &f);
  RacketPoseEstimate e;
  est.Estimate(0.0, frames[0].views.data(), 3, &e);
  const long before = test_support::Allocations();
  int ok = 0;
  for (int k = 0; k < 10; ++k) ok += est.Estimate(k / 60.0, frames[k].views.data(), 3, &e);
  EXPECT_EQ(test_support::Allocations() - before, 0);
  EXPECT_EQ(ok, 10);
}

}  // namespace
}  // namespace ttbot::perception
