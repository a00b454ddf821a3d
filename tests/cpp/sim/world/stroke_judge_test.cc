// Stroke judge: the reward against a hand computation on a constructed trajectory, the gate,
// the classification of returned, net, out and missed balls, min_distance, and the ring's
// storage rule.
#include "sim/world/stroke_judge.h"

#include <gtest/gtest.h>

#include <cmath>

namespace ttbot::sim {
namespace {

using Eigen::Vector3d;

StrokeRewardConfig HandConfig() {
  StrokeRewardConfig c;
  c.alpha = 0.3;
  c.beta = 0.7;
  c.c_w = 50.0;
  c.window = 0.02;
  c.sigma_p = 0.1;
  return c;
}

// A window that ends between 500 Hz (and 100 Hz) samples, so counts do not hang on rounding.
StrokeRewardConfig OffGridConfig() {
  StrokeRewardConfig c = HandConfig();
  c.window = 0.021;
  return c;
}

// Nine samples 10 ms apart, t = 0.00 … 0.08, the racket contact at t_h = 0.045 (between the
// ticks at 0.04 and 0.05). With window 0.02 the samples at 0.03, 0.04, 0.05, 0.06 are in K,
// |t − t_h| = 0.015, 0.005, 0.005, 0.015. `sign` = −1 reverses every racket velocity.
void FeedHandTrajectory(StrokeJudge* j, double sign = 1.0) {
  const Vector3d still = Vector3d::Zero();
  // Before the window: far apart (d = 0.5, 0.4, 0.3 m).
  j->AddSample(0.00, Vector3d(-1.0, 0, 1.0), Vector3d(-5, 0, 0), Vector3d(-1.5, 0, 1.0), sign * Vector3d(1, 0, 0));
  j->AddSample(0.01, Vector3d(-1.1, 0, 1.0), Vector3d(-5, 0, 0), Vector3d(-1.5, 0, 1.0), sign * Vector3d(1, 0, 0));
  j->AddSample(0.02, Vector3d(-1.2, 0, 1.0), Vector3d(-5, 0, 0), Vector3d(-1.5, 0, 1.0), sign * Vector3d(1, 0, 0));
  // t = 0.03: d = b − r = (0.10, 0, 0), ‖d‖² = 0.01; ṙ = (3, 0, 4), ṙ·d = 0.3 > 0.
  j->AddSample(0.03, Vector3d(-1.50, 0, 1.00), Vector3d(-5, 0, 0), Vector3d(-1.60, 0, 1.00), sign * Vector3d(3, 0, 4));
  // t = 0.04: d = (0.05, 0, 0), ‖d‖² = 0.0025; ṙ = (4, 0, 3), ṙ·d = 0.2 > 0.
  j->AddSample(0.04, Vector3d(-1.52, 0, 0.99), Vector3d(-5, 0, 0), Vector3d(-1.57, 0, 0.99), sign * Vector3d(4, 0, 3));
  j->OnContact(0.045, Contact::kRobotRacket, Vector3d(-1.53, 0, 0.99));
  // t = 0.05: d = (0.05, 0, 0.01), ‖d‖² = 0.0026; ṙ = (0, 0, 5), ṙ·d = 0.05 > 0. The ball's
  // first velocity after the hit: (6, 0, 8).
  j->AddSample(0.05, Vector3d(-1.50, 0, 1.00), Vector3d(6, 0, 8), Vector3d(-1.55, 0, 0.99), sign * Vector3d(0, 0, 5));
  // t = 0.06: d = (0.07, 0, 0.02); ṙ = (−1, 0, 0), ṙ·d = −0.07 < 0: gated off (for sign = 1).
  j->AddSample(0.06, Vector3d(-1.46, 0, 1.01), Vector3d(6, 0, 8), Vector3d(-1.53, 0, 0.99), sign * Vector3d(-1, 0, 0));
  // After the window (and beyond t_h + window: not stored).
  j->AddSample(0.07, Vector3d(-1.40, 0, 1.10), Vector3d(6, 0, 8), Vector3d(-1.53, 0, 0.99), still);
  j->AddSample(0.08, Vector3d(-1.34, 0, 1.18), Vector3d(6, 0, 8), Vector3d(-1.53, 0, 0.99), still);
}

TEST(StrokeJudgeTest, RewardEqualsAHandComputation) {
  StrokeJudge judge(TableConfig{}, HandConfig());
  judge.SetRequiredBallVelocity(Vector3d(4, 0, 3));  // u, ‖u‖ = 5
  FeedHandTrajectory(&judge);
  const StrokeOutcome o = judge.Finish();

  // Weights w = exp(−50 |t − t_h|): exp(−0.75) = 0.4723665527410147 (t = 0.03, 0.06),
  // exp(−0.25) = 0.7788007830714049 (t = 0.04, 0.05); Σ w = 2.502334671624839.
  const double w_far = std::exp(-0.75), w_near = std::exp(-0.25);
  const double w_sum = w_far + w_near + w_near + w_far;
  // R_p terms, exp(−‖d‖² / 0.01):  t = 0.03: exp(−1)    → w·0.36788 = 0.17377394345044514
  //                                 t = 0.04: exp(−0.25) → w·0.77880 = 0.6065306597126334
  //                                 t = 0.05: exp(−0.26) → w·0.77105 = 0.6004955788122659
  //                                 t = 0.06: gated off  → 0
  // Σ = 1.3808001819753444, R_p = 1.38080… / 2.50233… = 0.5518047596242394.
  const double rp = (w_far * std::exp(-1.0) + w_near * std::exp(-0.25) + w_near * std::exp(-0.26)) / w_sum;
  // R_v terms, cos∠(ṙ, u) with u = (4, 0, 3):  t = 0.03: (12 + 12) / 25 = 0.96
  //                                            t = 0.04: (16 + 9) / 25  = 1
  //                                            t = 0.05: 15 / 25        = 0.6
  // Σ w cos = 0.4534718906313741 + 0.7788007830714049 + 0.4672804698428429 = 1.699553143545622,
  // R_v = 0.6791869859845935.
  const double rv = (w_far * 0.96 + w_near * 1.0 + w_near * 0.6) / w_sum;
  // R = 0.3 R_p + 0.7 R_v = 0.6409723180764872.
  const double r = 0.3 * rp + 0.7 * rv;

  EXPECT_NEAR(rp, 0.5518047596242394, 1e-15);  // the arithmetic above, as written in the comments
  EXPECT_NEAR(rv, 0.6791869859845935, 1e-15);
  EXPECT_NEAR(o.reward_pos, rp, 1e-12);
  EXPECT_NEAR(o.reward_vel, rv, 1e-12);
  EXPECT_NEAR(o.reward, r, 1e-12);
  EXPECT_NEAR(o.reward, 0.6409723180764872, 1e-12);
  EXPECT_EQ(o.window_samples, 4);
  EXPECT_EQ(o.gated_samples, 3);
  EXPECT_TRUE(o.hit);
  EXPECT_EQ(o.hit_time, 0.045);
  EXPECT_EQ(o.reward_time, 0.045);
  // min over all samples: 0.05 m at t = 0.04 (t = 0.05: √0.0026 = 0.05099).
  EXPECT_NEAR(o.min_distance, 0.05, 1e-12);
  EXPECT_EQ(o.min_distance_time, 0.04);
  EXPECT_EQ(judge.dropped_samples(), 0);
}

TEST(StrokeJudgeTest, WithoutARequiredVelocityTheBallsVelocityAfterTheHitIsTheReference) {
  StrokeJudge judge(TableConfig{}, HandConfig());
  FeedHandTrajectory(&judge);
  const StrokeOutcome o = judge.Finish();
  // u = the ball velocity of the first sample after the hit (t = 0.05): (6, 0, 8), ‖u‖ = 10.
  //   t = 0.03: ṙ = (3, 0, 4): cos = (18 + 32) / 50 = 1
  //   t = 0.04: ṙ = (4, 0, 3): cos = (24 + 24) / 50 = 0.96
  //   t = 0.05: ṙ = (0, 0, 5): cos = 40 / 50 = 0.8
  const double w_far = std::exp(-0.75), w_near = std::exp(-0.25);
  const double rv = (w_far * 1.0 + w_near * 0.96 + w_near * 0.8) / (2 * w_far + 2 * w_near);
  EXPECT_NEAR(o.reward_vel, rv, 1e-12);
  EXPECT_NEAR(o.reward_pos, 0.5518047596242394, 1e-12);  // unchanged
}

TEST(StrokeJudgeTest, RacketMovingAwayContributesNothing) {
  StrokeJudge judge(TableConfig{}, HandConfig());
  judge.SetRequiredBallVelocity(Vector3d(4, 0, 3));
  FeedHandTrajectory(&judge, -1.0);
  const StrokeOutcome o = judge.Finish();
  // Reversed, only t = 0.06 moves toward the ball: ṙ = (1, 0, 0), ṙ·d = 0.07 > 0.
  //   R_p = exp(−0.75) exp(−(0.0049 + 0.0004) / 0.01) / Σ w,  R_v = exp(−0.75) · 4/5 / Σ w.
  const double w_far = std::exp(-0.75), w_near = std::exp(-0.25), w_sum = 2 * w_far + 2 * w_near;
  EXPECT_EQ(o.window_samples, 4);
  EXPECT_EQ(o.gated_samples, 1);
  EXPECT_NEAR(o.reward_pos, w_far * std::exp(-0.53) / w_sum, 1e-12);
  EXPECT_NEAR(o.reward_vel, w_far * 0.8 / w_sum, 1e-12);

  // A racket that stands still is never moving toward the ball.
  StrokeJudge still(TableConfig{}, HandConfig());
  still.SetRequiredBallVelocity(Vector3d(4, 0, 3));
  for (int k = 0; k < 9; ++k)
    still.AddSample(0.01 * k, Vector3d(-1.5 + 0.01 * k, 0, 1), Vector3d(1, 0, 0), Vector3d(-1.6, 0, 1), Vector3d::Zero());
  still.OnContact(0.045, Contact::kRobotRacket, Vector3d(-1.5, 0, 1));
  const StrokeOutcome s = still.Finish();
  EXPECT_EQ(s.gated_samples, 0);
  EXPECT_EQ(s.reward, 0.0);
}

// A 500 Hz flight after a hit at t = 0: samples along a straight line from `from` to `to`
// over `duration`, then the given contacts at their times.
struct Flight {
  Vector3d from, to;
  double duration;
};
void Fly(StrokeJudge* j, const Flight& f) {
  const int n = static_cast<int>(std::lround(f.duration / 0.002));
  const Vector3d v = (f.to - f.from) / f.duration;
  for (int k = 0; k <= n; ++k) {
    const double s = static_cast<double>(k) / n;
    j->AddSample(0.002 * k, f.from + s * (f.to - f.from), v, Vector3d(-1.8, 0, 1.0), Vector3d::Zero());
  }
}

TEST(StrokeJudgeTest, ReturnedBall) {
  StrokeJudge judge(TableConfig{}, StrokeRewardConfig{});
  judge.OnContact(0.3, Contact::kTable, Vector3d(-0.5, 0, 0.78));  // the serve's bounce: not a landing
  judge.OnContact(0.0, Contact::kRobotRacket, Vector3d(-1.5, 0, 1.0));
  // Crosses x = 0 at z = 1.0 (net top 0.9125) 0.3 s after the hit, well beyond the stored window.
  Fly(&judge, {Vector3d(-1.5, 0.1, 1.0), Vector3d(0.6, 0.1, 1.0), 0.42});
  judge.OnContact(0.45, Contact::kTable, Vector3d(0.8, 0.2, 0.78));
  judge.OnContact(0.50, Contact::kTable, Vector3d(1.2, 0.3, 0.78));  // a second bounce changes nothing
  const StrokeOutcome o = judge.Finish();
  EXPECT_TRUE(o.hit);
  EXPECT_TRUE(o.over_net);
  EXPECT_FALSE(o.net_touched);
  EXPECT_TRUE(o.landed);
  EXPECT_EQ(o.landing, Eigen::Vector2d(0.8, 0.2));
  EXPECT_TRUE(o.on_opponent_half);
  EXPECT_TRUE(o.returned);
}

TEST(StrokeJudgeTest, NetBall) {
  StrokeJudge judge(TableConfig{}, StrokeRewardConfig{});
  judge.OnContact(0.0, Contact::kRobotRacket, Vector3d(-1.5, 0, 1.0));
  // Into the net at z = 0.85 (< 0.9125, |y| < 0.915): the centre crosses x = 0 too low.
  Fly(&judge, {Vector3d(-1.5, 0, 0.85), Vector3d(0.02, 0, 0.85), 0.3});
  judge.OnContact(0.3, Contact::kNet, Vector3d(0.0, 0, 0.85));
  judge.OnContact(0.5, Contact::kTable, Vector3d(0.1, 0, 0.78));  // dribbles over: lands, but no return
  const StrokeOutcome o = judge.Finish();
  EXPECT_FALSE(o.over_net);
  EXPECT_TRUE(o.net_touched);
  EXPECT_TRUE(o.on_opponent_half);
  EXPECT_FALSE(o.returned);
}

TEST(StrokeJudgeTest, NetCordBallAndAroundThePostAreOverTheNet) {
  {
    StrokeJudge judge(TableConfig{}, StrokeRewardConfig{});
    judge.OnContact(0.0, Contact::kRobotRacket, Vector3d(-1.5, 0, 1.0));
    judge.OnContact(0.29, Contact::kNet, Vector3d(0.0, 0, 0.93));
    Fly(&judge, {Vector3d(-1.5, 0, 0.93), Vector3d(0.5, 0, 0.93), 0.4});
    judge.OnContact(0.45, Contact::kTable, Vector3d(0.6, 0, 0.78));
    const StrokeOutcome o = judge.Finish();
    EXPECT_TRUE(o.over_net);
    EXPECT_TRUE(o.net_touched);
    EXPECT_TRUE(o.returned);
  }
  {
    StrokeJudge judge(TableConfig{}, StrokeRewardConfig{});
    judge.OnContact(0.0, Contact::kRobotRacket, Vector3d(-1.5, 0, 1.0));
    // Below the net top but outside the net's half-width 0.7625 + 0.1525 = 0.915, above the table.
    Fly(&judge, {Vector3d(-1.5, 0.95, 0.80), Vector3d(0.5, 0.95, 0.80), 0.4});
    EXPECT_TRUE(judge.Finish().over_net);
  }
  {
    StrokeJudge judge(TableConfig{}, StrokeRewardConfig{});
    judge.OnContact(0.0, Contact::kRobotRacket, Vector3d(-1.5, 0, 1.0));
    // Outside the post but below the table's height: not over the net.
    Fly(&judge, {Vector3d(-1.5, 0.95, 0.70), Vector3d(0.5, 0.95, 0.70), 0.4});
    EXPECT_FALSE(judge.Finish().over_net);
  }
}

TEST(StrokeJudgeTest, NetCrossingHeightIsInterpolatedBetweenSamples) {
  TableConfig table;
  // Two samples straddling x = 0 a quarter of the way: z_c = 0.9 < 0.9125 in both cases, while
  // the sample before (first case) or after (second) is above the net top.
  for (const auto& [prev, next] : {std::pair{Vector3d(-0.1, 0, 1.0), Vector3d(0.3, 0, 0.6)},
                                   std::pair{Vector3d(-0.3, 0, 0.6), Vector3d(0.1, 0, 1.0)}}) {
    StrokeJudge judge(table, StrokeRewardConfig{});
    judge.OnContact(0.0, Contact::kRobotRacket, prev);
    judge.AddSample(0.002, prev, Vector3d(100, 0, 0), Vector3d(-1.8, 0, 1), Vector3d::Zero());
    judge.AddSample(0.004, next, Vector3d(100, 0, 0), Vector3d(-1.8, 0, 1), Vector3d::Zero());
    EXPECT_FALSE(judge.Finish().over_net) << prev.transpose() << " -> " << next.transpose();
  }
  // Only the first crossing counts: too low, back, then high.
  StrokeJudge judge(table, StrokeRewardConfig{});
  judge.OnContact(0.0, Contact::kRobotRacket, Vector3d(-0.1, 0, 0.85));
  const Vector3d path[] = {{-0.1, 0, 0.85}, {0.1, 0, 0.85}, {-0.1, 0, 1.0}, {0.1, 0, 1.0}};
  for (int k = 0; k < 4; ++k) judge.AddSample(0.002 * (k + 1), path[k], Vector3d::Zero(), Vector3d(-1.8, 0, 1), Vector3d::Zero());
  EXPECT_FALSE(judge.Finish().over_net);
}

TEST(StrokeJudgeTest, BallLandingOut) {
  TableConfig table;
  {
    StrokeJudge judge(table, StrokeRewardConfig{});
    judge.OnContact(0.0, Contact::kRobotRacket, Vector3d(-1.5, 0, 1.0));
    Fly(&judge, {Vector3d(-1.5, 0, 1.0), Vector3d(1.5, 0, 1.0), 0.4});
    judge.OnContact(0.6, Contact::kFloor, Vector3d(2.0, 0, 0.02));  // long
    const StrokeOutcome o = judge.Finish();
    EXPECT_TRUE(o.over_net);
    EXPECT_FALSE(o.landed);
    EXPECT_FALSE(o.on_opponent_half);
    EXPECT_FALSE(o.returned);
  }
  {
    // The end face of the table: centre below the surface, no landing.
    StrokeJudge judge(table, StrokeRewardConfig{});
    judge.OnContact(0.0, Contact::kRobotRacket, Vector3d(-1.5, 0, 1.0));
    Fly(&judge, {Vector3d(-1.5, 0, 1.0), Vector3d(1.0, 0, 1.0), 0.4});
    judge.OnContact(0.5, Contact::kTable, Vector3d(1.39, 0, 0.75));
    EXPECT_FALSE(judge.Finish().landed);
  }
  // Edge tolerance r = 0.02: centre 1.385 (≤ 1.39) is on the half, y 0.785 (> 0.7825) is not;
  // a landing on the robot's own half (x < 0) is not either.
  const struct { Vector3d at; bool on_half; } cases[] = {
      {{1.385, 0.0, 0.78}, true}, {{0.5, 0.78, 0.78}, true}, {{0.5, 0.785, 0.78}, false}, {{-0.2, 0.0, 0.78}, false}};
  for (const auto& c : cases) {
    StrokeJudge judge(table, StrokeRewardConfig{});
    judge.OnContact(0.0, Contact::kRobotRacket, Vector3d(-1.5, 0, 1.0));
    Fly(&judge, {Vector3d(-1.5, 0, 1.0), Vector3d(1.0, 0, 1.0), 0.4});
    judge.OnContact(0.5, Contact::kTable, c.at);
    const StrokeOutcome o = judge.Finish();
    EXPECT_TRUE(o.landed);
    EXPECT_EQ(o.on_opponent_half, c.on_half) << c.at.transpose();
    EXPECT_EQ(o.returned, c.on_half) << c.at.transpose();
  }
}

TEST(StrokeJudgeTest, NoHit) {
  StrokeJudge judge(TableConfig{}, OffGridConfig());
  // The ball passes the racket; the closest sample (d = 0.04 at t = 0.03) is the reward's t_h.
  const double xs[] = {-1.2, -1.3, -1.4, -1.5, -1.6, -1.7, -1.8};
  for (int k = 0; k < 7; ++k)
    judge.AddSample(0.01 * k, Vector3d(xs[k], 0.04, 1.0), Vector3d(-10, 0, 0), Vector3d(-1.5, 0, 1.0), Vector3d(0, 1, 0));
  judge.OnContact(0.1, Contact::kTable, Vector3d(-1.0, 0, 0.78));  // contacts without a hit count for nothing
  judge.OnContact(0.1, Contact::kNet, Vector3d(0.0, 0, 0.85));
  const StrokeOutcome o = judge.Finish();
  EXPECT_FALSE(o.hit);
  EXPECT_FALSE(o.landed);
  EXPECT_FALSE(o.net_touched);
  EXPECT_FALSE(o.over_net);
  EXPECT_FALSE(o.returned);
  EXPECT_NEAR(o.min_distance, 0.04, 1e-12);
  EXPECT_EQ(o.min_distance_time, 0.03);
  EXPECT_EQ(o.reward_time, 0.03);
  // Window: t = 0.01 … 0.05, all gated (ṙ = (0, 1, 0), d_y = 0.04 > 0).
  EXPECT_EQ(o.window_samples, 5);
  EXPECT_EQ(o.gated_samples, 5);
  // No plan and no hit: the cos terms are 0.
  EXPECT_EQ(o.reward_vel, 0.0);
  EXPECT_GT(o.reward_pos, 0.0);
}

TEST(StrokeJudgeTest, MinDistanceCountsSamplesThatAreNotStored) {
  StrokeJudge judge(TableConfig{}, HandConfig());
  judge.OnContact(0.0, Contact::kRobotRacket, Vector3d(-1.5, 0, 1.0));
  judge.AddSample(0.01, Vector3d(-1.5, 0, 1.0), Vector3d::Zero(), Vector3d(-1.6, 0, 1.0), Vector3d::Zero());
  // 0.5 s after the hit, beyond t_h + window: not stored, but the closest sample.
  judge.AddSample(0.5, Vector3d(-1.5, 0, 1.0), Vector3d::Zero(), Vector3d(-1.51, 0, 1.0), Vector3d::Zero());
  const StrokeOutcome o = judge.Finish();
  EXPECT_NEAR(o.min_distance, 0.01, 1e-12);
  EXPECT_EQ(o.min_distance_time, 0.5);
  EXPECT_EQ(o.window_samples, 1);
  EXPECT_EQ(judge.dropped_samples(), 0);  // not needed is not dropped
}

TEST(StrokeJudgeTest, FullRingOverwritesOnlySamplesBeforeTheWindow) {
  const int n = StrokeJudge::kCapacity + 88;
  {
    // Approaching: the closest sample is always the newest, so the oldest is always before
    // t_h − window and is overwritten; the window (t_h − 0.021 … t_h at 500 Hz: 11 samples) is
    // complete.
    StrokeJudge judge(TableConfig{}, OffGridConfig());
    for (int k = 0; k < n; ++k)
      judge.AddSample(0.002 * k, Vector3d(-1.5 + 0.001 * (n - k), 0, 1), Vector3d::Zero(), Vector3d(-1.5, 0, 1),
                      Vector3d(1, 0, 0));
    const StrokeOutcome o = judge.Finish();
    EXPECT_EQ(judge.dropped_samples(), 0);
    EXPECT_EQ(o.window_samples, 11);
    EXPECT_NEAR(o.reward_time, 0.002 * (n - 1), 1e-12);
  }
  {
    // The closest sample is the first; the ring fills, and every later sample would push out
    // the candidate t_h itself: they are dropped (88 of them) and the window keeps t_h.
    StrokeJudge judge(TableConfig{}, OffGridConfig());
    for (int k = 0; k < n; ++k)
      judge.AddSample(0.002 * k, Vector3d(-1.5 + 0.001 * (k + 1), 0, 1), Vector3d::Zero(), Vector3d(-1.5, 0, 1),
                      Vector3d(1, 0, 0));
    const StrokeOutcome o = judge.Finish();
    EXPECT_EQ(judge.dropped_samples(), 88);
    EXPECT_EQ(o.reward_time, 0.0);
    EXPECT_EQ(o.window_samples, 11);  // t = 0 … 0.02
    EXPECT_NEAR(o.min_distance, 0.001, 1e-12);
  }
  {
    // Samples so dense (10 µs) that the whole ring lies inside the window: nothing can go, the
    // overflow is dropped but still updates min_distance.
    StrokeJudge judge(TableConfig{}, OffGridConfig());
    for (int k = 0; k < n; ++k)
      judge.AddSample(1e-5 * k, Vector3d(-1.5 + 0.001 * (n - k), 0, 1), Vector3d::Zero(), Vector3d(-1.5, 0, 1),
                      Vector3d(1, 0, 0));
    const StrokeOutcome o = judge.Finish();
    EXPECT_EQ(judge.dropped_samples(), 88);
    EXPECT_NEAR(o.min_distance, 0.001, 1e-12);
    EXPECT_NEAR(o.min_distance_time, 1e-5 * (n - 1), 1e-15);
    EXPECT_EQ(o.window_samples, StrokeJudge::kCapacity);
  }
  {
    // Reset empties everything.
    StrokeJudge judge(TableConfig{}, HandConfig());
    FeedHandTrajectory(&judge);
    judge.Reset();
    const StrokeOutcome o = judge.Finish();
    EXPECT_FALSE(o.hit);
    EXPECT_EQ(o.window_samples, 0);
    EXPECT_TRUE(std::isinf(o.min_distance));
    EXPECT_EQ(o.reward, 0.0);
  }
}

}  // namespace
}  // namespace ttbot::sim
