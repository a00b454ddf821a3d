// The ball pipeline on projected detections: 3-D points and states against the truth, false
// blobs kept out, and the perceived flights counted as the planner needs them.
#include "perception/ball_pipeline.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cstdio>
#include <vector>

#include "sim/imaging/projected_ball_camera.h"
#include "sim/world/camera_rig.h"
#include "support/allocation_counter.h"

namespace ttbot::perception {
namespace {

constexpr double kRadius = 0.02;

// Independent truth: gravity + quadratic drag at 0.1 ms Euler steps, table bounce reflecting v_z
// with restitution 0.9 and keeping 0.8 of the tangential velocity.
struct Ball {
  Eigen::Vector3d p, v;
  void Advance(double dt) {
    for (int i = 0, n = static_cast<int>(dt / 1e-4 + 0.5); i < n; ++i) {
      const Eigen::Vector3d a = Eigen::Vector3d(0, 0, -9.81) - 0.1 * v.norm() * v;
      v += 1e-4 * a;
      p += 1e-4 * v;
      if (p.z() < 0.76 + kRadius && v.z() < 0 && std::abs(p.x()) < 1.37 && std::abs(p.y()) < 0.7625) {
        v.z() = -0.9 * v.z();
        v.x() *= 0.8;
        v.y() *= 0.8;
      }
    }
  }
};

struct Rig {
  std::vector<CameraModel> cameras;
  std::vector<sim::ProjectedBallCamera> projected;
  explicit Rig(const sim::ProjectedBallConfig& pc, int dead = -1) {
    int c = 0;
    for (const auto& cfg : sim::CameraRig{}.ball_cameras) {
      cameras.push_back(CameraModel::FromConfig(cfg));
      sim::CameraFaultPlan faults;
      if (c == dead) faults.dead_from_s = 0.0;
      projected.emplace_back(cameras.back(), kRadius, pc, 11 + c, faults);
      ++c;
    }
  }
};

struct Frames {
  BallDetection det[4][4];
  CameraCandidates cand[4];
  void Observe(Rig* rig, double t, const Eigen::Vector3d& p, bool present) {
    for (int c = 0; c < 4; ++c) cand[c] = {det[c], rig->projected[c].Detect(t, p, present, det[c], 4)};
  }
};

BallPipelineConfig DefaultConfig() {
  BallPipelineConfig c;
  c.filter.ball.k_drag = 0.1;
  return c;
}

TEST(BallPipeline, PointsAndStatesFollowTheBallAndFalseBlobsStayOut) {
  sim::ProjectedBallConfig pc;
  pc.pixel_sigma = 0.25;
  pc.false_blob_rate = 0.5;  // a false candidate in every other frame of every camera
  Rig rig(pc);
  BallPipeline pipe(rig.cameras.data(), 4, DefaultConfig());
  Frames f;
  double sum2 = 0, vsum2 = 0;
  int points = 0, false_points = 0, frames = 0, states_after_50ms = 0;
  const long before = test_support::Allocations();
  for (int serve = 0; serve < 6; ++serve) {
    Ball b{{1.5, 0.1 * serve - 0.3, 1.0}, {-6.0, 0.3 - 0.1 * serve, 1.8}};
    const double t0 = serve * 2.0;
    for (int k = 0; k < 130; ++k) {  // 0.65 s: past the bounce to the robot's plane
      const double t = t0 + k * 0.005;
      f.Observe(&rig, t, b.p, true);
      const FrameSetResult& r = pipe.Process(t, f.cand);
      ++frames;
      if (r.have_point) {
        const double e = (r.point.point - b.p).norm();
        ++points;
        if (e > 0.02) ++false_points;
        else sum2 += e * e;
      }
      if (r.have_state && k * 0.005 >= 0.05) {
        vsum2 += (r.state.vel - b.v).squaredNorm();
        ++states_after_50ms;
      }
      if (r.have_state) EXPECT_EQ(r.flight_id, serve + 1) << "serve " << serve << " frame " << k;
      b.Advance(0.005);
    }
    for (int k = 0; k < 200; ++k) pipe.Process(t0 + 0.65 + k * 0.005, (f.Observe(&rig, 0, b.p, false), f.cand));
  }
  EXPECT_EQ(test_support::Allocations() - before, 0);
  const double rms = std::sqrt(sum2 / (points - false_points));
  const double vrms = std::sqrt(vsum2 / states_after_50ms);
  std::printf("frames %d, points %d (%.2f %%), false %d, 3-D RMS %.2f mm, velocity RMS after 50 ms %.3f m/s\n", frames,
              points, 100.0 * points / frames, false_points, 1e3 * rms, vrms);
  EXPECT_GE(points, 0.99 * frames);
  EXPECT_LE(false_points, 0.005 * frames);
  EXPECT_LE(rms, 3e-3);
  EXPECT_LE(vrms, 0.25);  // through a bounce the truth here is not the filter's rebound model
}

TEST(BallPipeline, NewServeWhileTheOldBallIsSeenIsANewFlightAndAShortGapIsNot) {
  sim::ProjectedBallConfig pc;
  pc.false_blob_rate = 0;
  pc.drop_probability = 0;
  pc.miss_probability = 0;
  Rig rig(pc);
  BallPipeline pipe(rig.cameras.data(), 4, DefaultConfig());
  Frames f;
  Ball b{{1.5, 0.0, 1.0}, {-6.0, 0.0, 1.8}};
  double t = 0;
  for (int k = 0; k < 40; ++k, t += 0.005, b.Advance(0.005)) pipe.Process(t, (f.Observe(&rig, t, b.p, true), f.cand));
  EXPECT_EQ(pipe.last().flight_id, 1);
  // All cameras miss 6 frames (30 ms): the same ball, the same flight.
  for (int k = 0; k < 6; ++k, t += 0.005, b.Advance(0.005)) pipe.Process(t, (f.Observe(&rig, t, b.p, false), f.cand));
  for (int k = 0; k < 20; ++k, t += 0.005, b.Advance(0.005)) pipe.Process(t, (f.Observe(&rig, t, b.p, true), f.cand));
  EXPECT_EQ(pipe.last().flight_id, 1);
  EXPECT_TRUE(pipe.last().have_state);
  // A new ball from the launcher, the same way, while the old one was still tracked.
  Ball serve{{1.5, 0.2, 1.0}, {-6.0, -0.5, 1.8}};
  for (int k = 0; k < 20; ++k, t += 0.005, serve.Advance(0.005))
    pipe.Process(t, (f.Observe(&rig, t, serve.p, true), f.cand));
  EXPECT_EQ(pipe.last().flight_id, 2);
  // (the loop has advanced the truth by one frame past the last processed one)
  EXPECT_LT((pipe.last().state.pos + 0.005 * pipe.last().state.vel - serve.p).norm(), 0.01);
  // The ball is hit back: a new flight the other way.
  serve.v = Eigen::Vector3d(5.0, 0.5, 1.5);
  for (int k = 0; k < 20; ++k, t += 0.005, serve.Advance(0.005))
    pipe.Process(t, (f.Observe(&rig, t, serve.p, true), f.cand));
  EXPECT_EQ(pipe.last().flight_id, 3);
  EXPECT_GT(pipe.last().state.vel.x(), 4.0);
}

// What the robot publishes as TT_BALL_POSITION, in its order: each frame set's released points,
// then its own point when it is the ball's. A frame set processed twice (a realtime tick that read
// the clock of the previous one) must not come back later among a new track's first points: in a
// CI run it did, 0.38 s after it was seen, when the ball was hit back.
void FrameSetSeenTwiceThenHitBack(const BallPipelineConfig& config) {
  sim::ProjectedBallConfig pc;
  pc.false_blob_rate = 0;
  pc.drop_probability = 0;
  pc.miss_probability = 0;
  Rig rig(pc);
  BallPipeline pipe(rig.cameras.data(), 4, config);
  Frames f;
  std::vector<std::pair<double, Eigen::Vector3d>> truth, reported;
  const auto process = [&](double t, const Eigen::Vector3d& p) {
    const FrameSetResult& r = pipe.Process(t, (f.Observe(&rig, t, p, true), f.cand));
    for (int i = 0; i < r.released_n; ++i) reported.emplace_back(r.released[i].t, r.released[i].point);
    if (r.point_ok) reported.emplace_back(t, r.point.point);
  };
  Ball b{{1.5, 0.0, 1.0}, {-6.0, 0.0, 1.8}};
  double t = 0;
  for (int k = 0; k < 60; ++k, t += 0.005, b.Advance(0.005)) {
    truth.emplace_back(t, b.p);
    process(t, b.p);
    if (k == 20) process(t, b.p);  // the same exposure time again, with new detection noise
  }
  EXPECT_EQ(pipe.last().flight_id, 1);
  // Hit back: the first point after the hit lies within gated_report_m of the prediction and is
  // reported at once; the next ones are far and start the new flight's track.
  b.v = Eigen::Vector3d(5.0, 0.5, 1.5);
  for (int k = 0; k < 30; ++k, t += 0.005, b.Advance(0.005)) {
    truth.emplace_back(t, b.p);
    process(t, b.p);
  }
  EXPECT_EQ(pipe.last().flight_id, 2);
  ASSERT_FALSE(reported.empty());
  double newest = -1;
  std::vector<double> times;
  // A released point may precede one reported at once, by at most a new track's first points.
  const int frames = pipe.filter().config().reinit_frames + pipe.filter().config().init_points;
  for (const auto& [rt, p] : reported) {
    times.push_back(rt);
    EXPECT_GE(rt, newest - frames * 0.005 - 1e-9) << "a point of " << rt << " s reported after one of " << newest << " s";
    newest = std::max(newest, rt);
    const auto it = std::find_if(truth.begin(), truth.end(), [&](const auto& e) { return std::abs(e.first - rt) < 1e-9; });
    ASSERT_NE(it, truth.end());
    EXPECT_LT((p - it->second).norm(), 0.02) << "at " << rt << " s";
  }
  std::sort(times.begin(), times.end());
  EXPECT_EQ(std::adjacent_find(times.begin(), times.end()), times.end()) << "a frame time reported twice";
  EXPECT_GE(reported.size(), truth.size() - 2);  // every frame set's point but at most the hit's
}

TEST(BallPipeline, AFrameSetSeenTwiceIsReportedOnceAndANewTrackReleasesOnlyItsOwnPoints) {
  FrameSetSeenTwiceThenHitBack(DefaultConfig());
}

// With reinit_frames >= init_points the far points start the new track at once (the filter's
// kNewFlight, already tracking): it is a new flight all the same, and releases its points.
TEST(BallPipeline, FarPointsThatStartTheTrackAtOnceAreANewFlight) {
  BallPipelineConfig c = DefaultConfig();
  c.filter.reinit_frames = c.filter.init_points + 1;
  FrameSetSeenTwiceThenHitBack(c);
}

TEST(BallPipeline, OneDeadCameraStillGivesPoints) {
  sim::ProjectedBallConfig pc;
  pc.drop_probability = 0;
  Rig rig(pc, /*dead=*/2);
  BallPipeline pipe(rig.cameras.data(), 4, DefaultConfig());
  Frames f;
  Ball b{{1.5, 0.0, 1.0}, {-6.0, -0.4, 1.8}};
  int points = 0;
  double sum2 = 0;
  for (int k = 0; k < 120; ++k, b.Advance(0.005)) {
    const FrameSetResult& r = pipe.Process(k * 0.005, (f.Observe(&rig, k * 0.005, b.p, true), f.cand));
    EXPECT_EQ(r.frames, 3);
    if (r.have_point && (r.point.point - b.p).norm() < 0.02) ++points, sum2 += (r.point.point - b.p).squaredNorm();
    EXPECT_EQ(r.camera_mask & (1 << 2), 0);
  }
  std::printf("one camera dead: %d/120 points, 3-D RMS %.2f mm\n", points, 1e3 * std::sqrt(sum2 / points));
  EXPECT_GE(points, 118);
  EXPECT_LE(std::sqrt(sum2 / points), 6e-3);
}

}  // namespace
}  // namespace ttbot::perception
