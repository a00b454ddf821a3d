// A camera's faults frame by frame against what the config says: a burst is exactly
// drop_burst_frames consecutive missing frames, bursts start at the configured Poisson rate, false
// blobs appear in the configured share of frames (binomial interval), uniformly over the image and
// at ball-like depths, and dead and frozen cameras from their times on.
#include "sim/imaging/camera_fault_state.h"

#include <gtest/gtest.h>

#include <cmath>
#include <vector>

namespace ttbot::sim {
namespace {

constexpr double kFps = 200.0;

// The runs of consecutive burst frames over n frames.
std::vector<int> BurstRuns(CameraFaultState* s, int n) {
  std::vector<int> runs;
  int run = 0;
  bool blob;
  FalseBlob b;
  for (int i = 0; i < n; ++i) {
    if (s->Next(i / kFps, &blob, &b) == CameraFaultState::Fate::kBurst) {
      ++run;
    } else if (run > 0) {
      runs.push_back(run);
      run = 0;
    }
  }
  return runs;
}

TEST(CameraFaultState, BurstsAreExactlyTenFramesAtTheConfiguredRate) {
  CameraFaultsConfig f;
  f.drop_burst_interval_s = 0.5;  // a high rate, so that bursts would touch if nothing kept them apart
  const CameraFaultPlan plan = BallCameraFaultPlan(f, 2, kFps);
  EXPECT_DOUBLE_EQ(plan.burst_start_probability, 1.0 / (0.5 * kFps));
  CameraFaultState s(plan, 7);
  const int n = 200000;  // 1000 s
  const std::vector<int> runs = BurstRuns(&s, n);
  for (const int r : runs) ASSERT_EQ(r, 10);
  // Starts are Bernoulli(p) over the frames outside a burst and not right after one.
  const double p = plan.burst_start_probability;
  const double eligible = n - 11.0 * runs.size();
  const double expected = p * eligible, sd = std::sqrt(eligible * p * (1 - p));
  std::printf("%zu bursts of 10 in %d frames (expected %.0f +- %.0f)\n", runs.size(), n, expected, sd);
  EXPECT_NEAR(runs.size(), expected, 4 * sd);
  EXPECT_EQ(s.burst_frames_dropped(), 10 * static_cast<int64_t>(runs.size()));
  // No burst configured: none.
  CameraFaultState clean(BallCameraFaultPlan(CameraFaultsConfig{}, 2, kFps), 7);
  EXPECT_TRUE(BurstRuns(&clean, 20000).empty());
}

TEST(CameraFaultState, FalseBlobsInFivePercentOfFramesUniformAndBallLike) {
  CameraFaultsConfig f;
  f.false_blob_probability = 0.05;
  CameraFaultState s(BallCameraFaultPlan(f, 0, kFps), 3);
  const int n = 40000;
  int blobs = 0;
  double su = 0, sv = 0, dmin = 1e9, dmax = -1e9;
  for (int i = 0; i < n; ++i) {
    bool has = false;
    FalseBlob b;
    ASSERT_EQ(s.Next(i / kFps, &has, &b), CameraFaultState::Fate::kDeliver);
    if (!has) continue;
    ++blobs;
    su += b.u, sv += b.v;
    dmin = std::min(dmin, b.depth_m), dmax = std::max(dmax, b.depth_m);
    ASSERT_TRUE(b.u >= 0 && b.u < 1 && b.v >= 0 && b.v < 1);
  }
  const double rate = static_cast<double>(blobs) / n, sd = std::sqrt(0.05 * 0.95 / n);
  std::printf("false blobs in %.4f of %d frames (configured 0.05 +- %.4f)\n", rate, n, sd);
  EXPECT_NEAR(rate, 0.05, 4 * sd);
  // Uniform: the mean of U(0, 1) over ~2000 draws is 0.5 within 4 × 0.29/√2000.
  EXPECT_NEAR(su / blobs, 0.5, 4 * 0.2887 / std::sqrt(blobs));
  EXPECT_NEAR(sv / blobs, 0.5, 4 * 0.2887 / std::sqrt(blobs));
  EXPECT_GE(dmin, CameraFaultState::kBlobNearM);
  EXPECT_LE(dmax, CameraFaultState::kBlobFarM);
  EXPECT_EQ(s.false_blobs(), blobs);
}

TEST(CameraFaultState, DeadAndFrozenFromTheirTimes) {
  CameraFaultsConfig f;
  f.dead_ball_cameras = {1, 3};
  f.dead_from_s = 2.0;
  f.frozen_ball_cameras = {0};
  f.frozen_from_s = 1.0;
  f.dead_opponent_cameras = {2};
  auto fate = [](const CameraFaultPlan& p, double t) {
    CameraFaultState s(p, 1);
    bool blob;
    FalseBlob b;
    return s.Next(t, &blob, &b);
  };
  using F = CameraFaultState::Fate;
  for (int c = 0; c < 4; ++c) {
    const CameraFaultPlan p = BallCameraFaultPlan(f, c, kFps);
    EXPECT_EQ(fate(p, 1.999), c == 0 ? F::kFrozen : F::kDeliver) << c;
    EXPECT_EQ(fate(p, 2.0), c == 0 ? F::kFrozen : (c == 1 || c == 3) ? F::kDead : F::kDeliver) << c;
    EXPECT_EQ(fate(p, 0.999), F::kDeliver) << c;
  }
  for (int c = 0; c < 3; ++c) EXPECT_EQ(fate(OpponentCameraFaultPlan(f, c), 2.0), c == 2 ? F::kDead : F::kDeliver) << c;
  CameraFaultsConfig bad;
  bad.dead_ball_cameras = {4};
  EXPECT_THROW(bad.CheckAgainstRig(4, 3), std::invalid_argument);
  bad.dead_ball_cameras = {9};
  EXPECT_THROW(bad.Check(), std::invalid_argument);
}

}  // namespace
}  // namespace ttbot::sim
