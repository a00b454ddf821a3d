// Stroke judge: the classification of returned, net, out and missed balls, min_distance, and
// that its reward is the striking-point paper's (prediction/striking_reward.h, tested there
// against a hand computation) on the truth samples, centred on the plan's t_h.
#include "sim/world/stroke_judge.h"

#include <gtest/gtest.h>

#include <cmath>

namespace ttbot::sim {
namespace {

using Eigen::Vector3d;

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
  StrokeJudge judge(TableConfig{}, prediction::StrikingRewardConfig{});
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
  StrokeJudge judge(TableConfig{}, prediction::StrikingRewardConfig{});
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
    StrokeJudge judge(TableConfig{}, prediction::StrikingRewardConfig{});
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
    StrokeJudge judge(TableConfig{}, prediction::StrikingRewardConfig{});
    judge.OnContact(0.0, Contact::kRobotRacket, Vector3d(-1.5, 0, 1.0));
    // Below the net top but outside the net's half-width 0.7625 + 0.1525 = 0.915, above the table.
    Fly(&judge, {Vector3d(-1.5, 0.95, 0.80), Vector3d(0.5, 0.95, 0.80), 0.4});
    EXPECT_TRUE(judge.Finish().over_net);
  }
  {
    StrokeJudge judge(TableConfig{}, prediction::StrikingRewardConfig{});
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
    StrokeJudge judge(table, prediction::StrikingRewardConfig{});
    judge.OnContact(0.0, Contact::kRobotRacket, prev);
    judge.AddSample(0.002, prev, Vector3d(100, 0, 0), Vector3d(-1.8, 0, 1), Vector3d::Zero());
    judge.AddSample(0.004, next, Vector3d(100, 0, 0), Vector3d(-1.8, 0, 1), Vector3d::Zero());
    EXPECT_FALSE(judge.Finish().over_net) << prev.transpose() << " -> " << next.transpose();
  }
  // Only the first crossing counts: too low, back, then high.
  StrokeJudge judge(table, prediction::StrikingRewardConfig{});
  judge.OnContact(0.0, Contact::kRobotRacket, Vector3d(-0.1, 0, 0.85));
  const Vector3d path[] = {{-0.1, 0, 0.85}, {0.1, 0, 0.85}, {-0.1, 0, 1.0}, {0.1, 0, 1.0}};
  for (int k = 0; k < 4; ++k) judge.AddSample(0.002 * (k + 1), path[k], Vector3d::Zero(), Vector3d(-1.8, 0, 1), Vector3d::Zero());
  EXPECT_FALSE(judge.Finish().over_net);
}

TEST(StrokeJudgeTest, BallLandingOut) {
  TableConfig table;
  {
    StrokeJudge judge(table, prediction::StrikingRewardConfig{});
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
    StrokeJudge judge(table, prediction::StrikingRewardConfig{});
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
    StrokeJudge judge(table, prediction::StrikingRewardConfig{});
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
  StrokeJudge judge(TableConfig{}, prediction::StrikingRewardConfig{});
  // The ball passes the racket; the closest sample (d = 0.04 at t = 0.03) is the reward's t_h
  // when no plan gave one.
  const double xs[] = {-1.2, -1.3, -1.4, -1.5, -1.6, -1.7, -1.8};
  for (int k = 0; k < 7; ++k)
    judge.AddSample(0.01 * k, Vector3d(xs[k], 0.04, 1.0), Vector3d(-10, 0, 0), Vector3d(-1.5, 0, 1.0), Vector3d(1, 1, 0));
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
  EXPECT_EQ(o.reward_samples, 7);  // all within the horizon, racket +x, ball −x
  // f_v = −cos((−10, 0, 0), (1, 1, 0)) = 1/√2 at every sample.
  EXPECT_NEAR(o.reward_vel, 1.0 / std::sqrt(2.0), 1e-12);
}

TEST(StrokeJudgeTest, RewardIsThePapersOnTheTruthAroundThePlansStrikeTime) {
  prediction::StrikingRewardConfig c;
  c.alpha = 0.3;
  c.beta = 0.7;
  StrokeJudge judge(TableConfig{}, c);
  prediction::StrikingReward reference(c);
  judge.SetStrikeTime(0.5);  // an earlier plan's
  judge.SetStrikeTime(0.04);  // the last plan's counts
  for (int k = 0; k < 50; ++k) {
    const double t = 0.002 * k;
    const Vector3d b(-1.2 - 5.0 * t, 0.01, 1.0 + 0.2 * t), bd(k < 25 ? -5.0 : 4.0, 0.0, 0.2);
    const Vector3d r(-1.6 + 2.0 * t, 0.0, 1.0), rd(2.0, 0.3 * std::sin(30 * t), 0.1);
    judge.AddSample(t, b, bd, r, rd);
    reference.AddSample(t, b, bd, r, rd);
  }
  judge.OnContact(0.05, Contact::kRobotRacket, Vector3d(-1.45, 0, 1.0));
  const StrokeOutcome o = judge.Finish();
  const prediction::StrikingRewardValue v = reference.Evaluate(0.04);
  EXPECT_EQ(o.reward_time, 0.04);  // the plan's t_h, not the hit time
  EXPECT_EQ(o.reward_samples, 25);  // the ball is incoming for the first 25 samples only
  EXPECT_EQ(o.reward, v.reward);
  EXPECT_EQ(o.reward_pos, v.reward_pos);
  EXPECT_EQ(o.reward_vel, v.reward_vel);
  EXPECT_GT(o.reward, 0.0);
  judge.Reset();  // a new stroke forgets the strike time and the samples
  EXPECT_EQ(judge.Finish().reward_samples, 0);
}

TEST(StrokeJudgeTest, MinDistanceCountsEverySample) {
  StrokeJudge judge(TableConfig{}, prediction::StrikingRewardConfig{});
  judge.OnContact(0.0, Contact::kRobotRacket, Vector3d(-1.5, 0, 1.0));
  judge.AddSample(0.01, Vector3d(-1.5, 0, 1.0), Vector3d::Zero(), Vector3d(-1.6, 0, 1.0), Vector3d::Zero());
  // 0.5 s after the hit, a racket at rest: no reward sample, but the closest.
  judge.AddSample(0.5, Vector3d(-1.5, 0, 1.0), Vector3d::Zero(), Vector3d(-1.51, 0, 1.0), Vector3d::Zero());
  const StrokeOutcome o = judge.Finish();
  EXPECT_NEAR(o.min_distance, 0.01, 1e-12);
  EXPECT_EQ(o.min_distance_time, 0.5);
  EXPECT_EQ(o.reward_samples, 0);
  EXPECT_EQ(o.reward, 0.0);
}

}  // namespace
}  // namespace ttbot::sim
