// The fast vision mode's camera under the world's faults, against an independent reference: the
// same camera and seed without faults (the fault stream is separate, so every frame it leaves
// alone is identical). A dead camera delivers nothing; a frozen one repeats its last delivered
// frame's detections exactly; a burst is exactly 10 consecutive missing frames; a false blob adds
// one ball-like detection to ~5 % of frames (binomial interval).
#include "sim/imaging/projected_ball_camera.h"

#include <gtest/gtest.h>

#include <cmath>

#include "sim/world/camera_rig.h"

namespace ttbot::sim {
namespace {

constexpr double kRadius = 0.02;
constexpr double kFps = 200.0;

perception::CameraModel Camera() { return perception::CameraModel::FromConfig(CameraRig{}.ball_cameras[1]); }

// A ball crossing the table, seen by every ball camera.
Eigen::Vector3d Ball(double t) { return {-1.2 + 2.0 * std::fmod(t, 1.2), 0.1 * std::sin(t), 1.0}; }

TEST(ProjectedBallCamera, WithoutFaultsTheStreamIsUnchanged) {
  ProjectedBallConfig pc;
  ProjectedBallCamera a(Camera(), kRadius, pc, 5), b(Camera(), kRadius, pc, 5, CameraFaultPlan{}, 99);
  perception::BallDetection da[8], db[8];
  for (int i = 0; i < 2000; ++i) {
    const double t = i / kFps;
    const int na = a.Detect(t, Ball(t), true, da, 8), nb = b.Detect(t, Ball(t), true, db, 8);
    ASSERT_EQ(na, nb);
    for (int k = 0; k < na; ++k) ASSERT_EQ(da[k].pixel, db[k].pixel);
  }
}

TEST(ProjectedBallCamera, FalseBlobsAddOneBallLikeDetectionToFivePercentOfFrames) {
  ProjectedBallConfig pc;
  pc.false_blob_rate = 0.0;  // the mode's own false blobs off: every extra detection is the fault's
  CameraFaultsConfig f;
  f.false_blob_probability = 0.05;
  ProjectedBallCamera clean(Camera(), kRadius, pc, 5), faulty(Camera(), kRadius, pc, 5, BallCameraFaultPlan(f, 1, kFps), 8);
  perception::BallDetection dc[8], df[8];
  const int n = 20000;
  int extra = 0, delivered = 0;
  for (int i = 0; i < n; ++i) {
    const double t = i / kFps;
    const int nc = clean.Detect(t, Ball(t), true, dc, 8), nf = faulty.Detect(t, Ball(t), true, df, 8);
    if (nc < 0) {
      ASSERT_EQ(nf, -1);
      continue;
    }
    ++delivered;
    ASSERT_TRUE(nf == nc || nf == nc + 1);
    if (nf == nc + 1) {
      ++extra;
      const perception::BallDetection& blob = df[nf - 1];
      EXPECT_TRUE(Camera().InImage(blob.pixel));
      // A ball's size at 2–5 m, and the ball's score.
      EXPECT_GE(blob.radius_px, Camera().fx * kRadius / 5.0 - 1e-9);
      EXPECT_LE(blob.radius_px, Camera().fx * kRadius / 2.0 + 1e-9);
      if (nc > 0) EXPECT_EQ(blob.score, dc[0].score);
    }
  }
  const double rate = static_cast<double>(extra) / delivered, sd = std::sqrt(0.05 * 0.95 / delivered);
  std::printf("false blobs in %.4f of %d frames (configured 0.05 +- %.4f)\n", rate, delivered, sd);
  EXPECT_NEAR(rate, 0.05, 4 * sd);
  // The fault draws a blob before the ordinary drop: a few fall into frames dropped anyway.
  EXPECT_GE(faulty.faults().false_blobs(), extra);
  EXPECT_LE(faulty.faults().false_blobs() - extra, n - delivered);
}

TEST(ProjectedBallCamera, DeadFrozenAndBursts) {
  ProjectedBallConfig pc;
  pc.drop_probability = 0.0;  // only the bursts drop frames
  CameraFaultsConfig f;
  f.drop_burst_interval_s = 1.0;
  ProjectedBallCamera bursty(Camera(), kRadius, pc, 5, BallCameraFaultPlan(f, 1, kFps), 3);
  perception::BallDetection d[8];
  int run = 0, bursts = 0;
  for (int i = 0; i < 40000; ++i) {
    const double t = i / kFps;
    if (bursty.Detect(t, Ball(t), true, d, 8) < 0) {
      ++run;
    } else if (run > 0) {
      ASSERT_EQ(run, 10);
      ++bursts, run = 0;
    }
  }
  std::printf("%d bursts in 200 s (configured: one per second)\n", bursts);
  // A start per eligible frame with p = 1/(T fps); a burst and the frame after it are not eligible:
  // B = p (n − 11 B), B = p n / (1 + 11 p).
  const double p = 1.0 / kFps, expected = p * 40000 / (1 + 11 * p);
  EXPECT_NEAR(bursts, expected, 4 * std::sqrt(expected));
  // Frozen from 1 s: every later frame is the frame delivered last before 1 s, exactly.
  CameraFaultsConfig fr;
  fr.frozen_ball_cameras = {1};
  fr.frozen_from_s = 1.0;
  ProjectedBallCamera frozen(Camera(), kRadius, pc, 5, BallCameraFaultPlan(fr, 1, kFps), 3);
  perception::BallDetection last[8];
  int n_last = -1;
  for (int i = 0; i < 400; ++i) {
    const double t = i / kFps;
    const int n = frozen.Detect(t, Ball(t), true, d, 8);
    if (t < 1.0) {
      if (n >= 0) std::copy(d, d + n, last), n_last = n;
      continue;
    }
    ASSERT_EQ(n, n_last);
    for (int k = 0; k < n; ++k) ASSERT_EQ(d[k].pixel, last[k].pixel);
  }
  ASSERT_GT(n_last, 0);  // the ball was seen: the repeated frame holds it
  // Dead from 0.5 s: nothing from then on.
  CameraFaultsConfig dead;
  dead.dead_ball_cameras = {1};
  dead.dead_from_s = 0.5;
  ProjectedBallCamera gone(Camera(), kRadius, pc, 5, BallCameraFaultPlan(dead, 1, kFps), 3);
  for (int i = 0; i < 400; ++i) {
    const double t = i / kFps;
    const int n = gone.Detect(t, Ball(t), true, d, 8);
    if (t >= 0.5) ASSERT_EQ(n, -1);
    else ASSERT_GE(n, 0);
  }
}

}  // namespace
}  // namespace ttbot::sim
