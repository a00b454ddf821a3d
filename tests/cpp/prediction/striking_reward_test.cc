// The striking-point paper's reward (prediction/striking_reward.h): eqs. 10–15 on a scripted
// racket/ball pair against a hand computation, the condition of the sums, the truncation's
// bound, and the ring.
#include "prediction/striking_reward.h"

#include <gtest/gtest.h>

#include <cmath>
#include <random>

namespace ttbot::prediction {
namespace {

using Eigen::Vector3d;

StrikingRewardConfig HandConfig() {
  StrikingRewardConfig c;
  c.alpha = 0.3;
  c.beta = 0.7;
  c.c_w = 50.0;
  c.sigma_p_inv2 = {100.0, 400.0, 25.0};  // a different weight per axis
  c.weight_floor = 1e-4;                  // horizon ln(1e4) / 50 = 0.1842 s
  return c;
}

TEST(StrikingRewardTest, EqualsAHandComputationOfEqs10To15) {
  StrikingReward r(HandConfig());
  // t_h = 0.045. Counted samples (racket v_x > 0 towards the incoming ball, ball v_x < 0):
  //  t = 0.03: d = p_b − p_r = (0.10, 0, 0): ½ dᵀΣ_p d = ½ · 100 · 0.01 = 0.5;
  //            f_v = −(−5, 0, 0)·(3, 0, 4) / (5 · 5) = 15 / 25 = 0.6;  w = exp(−0.75)
  r.AddSample(0.03, Vector3d(-1.50, 0, 1.00), Vector3d(-5, 0, 0), Vector3d(-1.60, 0, 1.00), Vector3d(3, 0, 4));
  //  t = 0.04: d = (0.05, 0.05, 0): ½ (100 · 0.0025 + 400 · 0.0025) = 0.625;
  //            f_v = −(−4, 0, 3)·(4, 0, 3) / 25 = 7 / 25 = 0.28;  w = exp(−0.25)
  r.AddSample(0.04, Vector3d(-1.52, 0.05, 0.99), Vector3d(-4, 0, 3), Vector3d(-1.57, 0, 0.99), Vector3d(4, 0, 3));
  //  t = 0.05: d = (0, 0, 0.2): ½ · 25 · 0.04 = 0.5;  f_v = −(−3, 0, −4)·(5, 0, 0) / 25 = 0.6;  w = exp(−0.25)
  r.AddSample(0.05, Vector3d(-1.55, 0, 1.10), Vector3d(-3, 0, -4), Vector3d(-1.55, 0, 0.90), Vector3d(5, 0, 0));
  // Not counted: the racket moves away (t = 0.06), the ball is no longer incoming (t = 0.07).
  r.AddSample(0.06, Vector3d(-1.50, 0, 1.00), Vector3d(-5, 0, 0), Vector3d(-1.50, 0, 1.00), Vector3d(-1, 0, 0));
  r.AddSample(0.07, Vector3d(-1.40, 0, 1.10), Vector3d(6, 0, 8), Vector3d(-1.53, 0, 0.99), Vector3d(1, 0, 0));
  // Counted, but w = exp(−50 · 0.255) = 2.9e-6 < weight_floor: left out of the sums.
  r.AddSample(0.30, Vector3d(-2.50, 0, 1.00), Vector3d(-5, 0, 0), Vector3d(-2.50, 0, 1.00), Vector3d(1, 0, 0));
  EXPECT_EQ(r.stored(), 4);

  const StrikingRewardValue v = r.Evaluate(0.045);
  // Σ w = exp(−0.75) + 2 exp(−0.25) = 2.0299681188838243
  // R_p = (exp(−0.75) exp(−0.5) + exp(−0.25) exp(−0.625) + exp(−0.25) exp(−0.5)) / Σ w = 0.5791880957845726
  // R_v = (0.6 exp(−0.75) + 0.28 exp(−0.25) + 0.6 exp(−0.25)) / Σ w                    = 0.4772314460190238
  // R   = 0.3 R_p + 0.7 R_v                                                           = 0.5078184409486883
  const double w_far = std::exp(-0.75), w_near = std::exp(-0.25), w_sum = w_far + 2 * w_near;
  EXPECT_NEAR(w_sum, 2.0299681188838243, 1e-15);
  EXPECT_NEAR(v.reward_pos, (w_far * std::exp(-0.5) + w_near * std::exp(-0.625) + w_near * std::exp(-0.5)) / w_sum, 1e-15);
  EXPECT_NEAR(v.reward_pos, 0.5791880957845726, 1e-14);
  EXPECT_NEAR(v.reward_vel, 0.4772314460190238, 1e-14);
  EXPECT_NEAR(v.reward, 0.5078184409486883, 1e-14);
  EXPECT_EQ(v.samples, 3);
  EXPECT_EQ(v.t_h, 0.045);
  EXPECT_NEAR(HandConfig().Horizon(), 0.18420680743952367, 1e-15);
}

TEST(StrikingRewardTest, RacketStraightAgainstTheBallAtItScoresOne) {
  StrikingReward r(HandConfig());
  r.AddSample(0.0, Vector3d(-1.5, 0.2, 1.0), Vector3d(-6, 0, -1), Vector3d(-1.5, 0.2, 1.0), Vector3d(6, 0, 1));
  const StrikingRewardValue v = r.Evaluate(0.0);
  EXPECT_NEAR(v.reward_pos, 1.0, 1e-15);
  EXPECT_NEAR(v.reward_vel, 1.0, 1e-15);
  EXPECT_NEAR(v.reward, 1.0, 1e-15);
  // No counted sample: every term 0.
  StrikingReward none(HandConfig());
  none.AddSample(0.0, Vector3d(-1.5, 0, 1), Vector3d(-6, 0, 0), Vector3d(-1.5, 0, 1), Vector3d::Zero());
  EXPECT_EQ(none.Evaluate(0.0).samples, 0);
  EXPECT_EQ(none.Evaluate(0.0).reward, 0.0);
}

TEST(StrikingRewardTest, TruncationChangesTheRewardByLessThanItsBound) {
  // A 1 s stroke at 500 Hz, random geometry: the default floor against (practically) none.
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  StrikingRewardConfig full = HandConfig();
  full.weight_floor = 1e-300;
  StrikingReward a(HandConfig()), b(full);
  for (int k = 0; k < 500; ++k) {
    const double t = 0.002 * k;
    const Vector3d pb(-1.5 + 0.1 * u(rng), 0.1 * u(rng), 1.0 + 0.1 * u(rng)), vb(-5 + u(rng), u(rng), u(rng));
    const Vector3d pr(-1.5 + 0.1 * u(rng), 0.1 * u(rng), 1.0 + 0.1 * u(rng)), vr(2 + u(rng), u(rng), u(rng));
    a.AddSample(t, pb, vb, pr, vr);
    b.AddSample(t, pb, vb, pr, vr);
  }
  for (double t_h : {0.1, 0.5, 0.9}) {
    const StrikingRewardValue va = a.Evaluate(t_h), vb = b.Evaluate(t_h);
    EXPECT_LT(va.samples, vb.samples);
    // Left-out weight ≤ 2 floor / (1 − exp(−c_w dt)) ≈ 2.1e-3 against a total ≥ 0.95: |ΔR_p|, |ΔR_v| ≤ 4.5e-3.
    EXPECT_NEAR(va.reward_pos, vb.reward_pos, 4.5e-3) << t_h;
    EXPECT_NEAR(va.reward_vel, vb.reward_vel, 4.5e-3) << t_h;
    EXPECT_NE(va.reward, vb.reward);
  }
}

TEST(StrikingRewardTest, AFullRingOverwritesItsOldest) {
  StrikingReward r(HandConfig());
  const int n = StrikingReward::kCapacity + 10;
  for (int k = 0; k < n; ++k)
    r.AddSample(0.002 * k, Vector3d(-1.5, 0, 1), Vector3d(-5, 0, 0), Vector3d(-1.5, 0, 1), Vector3d(1, 0, 0));
  EXPECT_EQ(r.stored(), StrikingReward::kCapacity);
  EXPECT_EQ(r.overwritten(), 10);
  // The newest samples are kept: around the last one, the window is complete (horizon 0.184 s: 93 samples).
  EXPECT_EQ(r.Evaluate(0.002 * (n - 1)).samples, 93);
  // The overwritten first ten are gone: around t = 0 only t = 0.020 … 0.184 remain (83).
  EXPECT_EQ(r.Evaluate(0.0).samples, 83);
  r.Reset();
  EXPECT_EQ(r.stored(), 0);
}

TEST(StrikingRewardTest, BadConfigIsRefused) {
  StrikingRewardConfig c;
  c.c_w = 0.0;
  EXPECT_THROW(StrikingReward{c}, std::invalid_argument);
  c = StrikingRewardConfig{};
  c.sigma_p_inv2[1] = -1.0;
  EXPECT_THROW(StrikingReward{c}, std::invalid_argument);
}

}  // namespace
}  // namespace ttbot::prediction
