// The striking-point paper's database estimate and selector (prediction/striking_database.h,
// learned_striking_selector.h) against a direct transcription of eqs. (2)-(7).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <random>
#include <vector>

#include "prediction/learned_striking_selector.h"

namespace ttbot::prediction {
namespace {

struct Direct {
  double mu, c, var;
};

// Eqs. (3)-(6), written out with loops.
Direct DirectEstimate(const std::vector<StrikingEntry>& d, const StrikingDatabaseConfig& cfg, const Eigen::Vector3d& p) {
  double num = 0, den = 0, c = 0;
  for (const auto& e : d) {
    double q = 0;
    for (int k = 0; k < 3; ++k) q += (p[k] - e.pos[k]) * cfg.sigma_h_inv2[k] * (p[k] - e.pos[k]);
    const double f = std::exp(-0.5 * q);
    num += f * e.reward;
    den += f;
    c = std::max(c, f);
  }
  const double mu = den > 0 ? num / den : 1.0;
  const double fill = static_cast<double>(d.size()) / cfg.capacity;
  return {mu, c, cfg.gamma * std::pow(1 - fill, 2) * std::pow(1 - c, 2)};
}

std::vector<StrikingEntry> RandomDatabase(int n, std::mt19937_64* rng) {
  std::uniform_real_distribution<double> x(-1.9, -1.3), y(-0.8, 0.8), z(0.8, 1.3), r(-0.5, 1.0);
  std::vector<StrikingEntry> d(n);
  for (auto& e : d) {
    e.pos = Eigen::Vector3d(x(*rng), y(*rng), z(*rng));
    e.reward = r(*rng);
  }
  return d;
}

TEST(StrikingDatabase, EstimatesEqualTheDirectTranscriptionOfEqs3To6) {
  std::mt19937_64 rng(3);
  StrikingDatabaseConfig cfg;
  cfg.sigma_h_inv2 = Eigen::Vector3d(60.0, 120.0, 200.0);
  cfg.gamma = 0.4;
  for (int n : {1, 7, 50, 100}) {
    StrikingDatabase db(cfg);
    const auto d = RandomDatabase(n, &rng);
    std::string why;
    ASSERT_TRUE(db.Set(d, &why)) << why;
    double mean = 0, spread = 0;
    for (const auto& e : d) mean += e.reward / n;
    for (const auto& e : d) spread = std::max(spread, std::abs(e.reward - mean));
    for (int q = 0; q < 200; ++q) {
      const Eigen::Vector3d p = RandomDatabase(1, &rng)[0].pos;
      const StrikingEstimate e = db.Evaluate(p);
      const Direct want = DirectEstimate(d, cfg, p);
      // mu's kernel ratios are single precision (prediction/kernel_ratio_sums.h): within 2e-6 of
      // the rewards' spread about their mean; c and sigma^2 are double.
      EXPECT_NEAR(e.mu, want.mu, 2e-6 * spread + 1e-15);
      EXPECT_NEAR(e.confidence, want.c, 1e-14);
      EXPECT_NEAR(e.var, want.var, 1e-14);
      EXPECT_NEAR(db.Kernel(p, d[0].pos), DirectEstimate({{d[0].pos, 0.0}}, cfg, p).c, 1e-14);
    }
  }
}

TEST(StrikingDatabase, EmptyFullAndOnAnEntry) {
  StrikingDatabaseConfig cfg;
  cfg.capacity = 4;
  cfg.gamma = 0.5;
  StrikingDatabase db(cfg);
  const Eigen::Vector3d p(-1.6, 0.1, 1.0);
  StrikingEstimate e = db.Evaluate(p);  // empty: the paper's estimated reward 1, sigma^2 = gamma
  EXPECT_EQ(e.mu, 1.0);
  EXPECT_EQ(e.confidence, 0.0);
  EXPECT_EQ(e.var, 0.5);
  std::string why;
  ASSERT_TRUE(db.Set({{p, 0.3}, {p + Eigen::Vector3d(0, 0.5, 0), -0.2}}, &why));
  e = db.Evaluate(p);  // on an entry: c = 1, so sigma^2 = 0 whatever N
  EXPECT_EQ(e.confidence, 1.0);
  EXPECT_EQ(e.var, 0.0);
  EXPECT_NEAR(e.mu, (0.3 - 0.2 * std::exp(-0.5 * 0.25 * 100.0)) / (1 + std::exp(-0.5 * 0.25 * 100.0)), 2e-6 * 0.25);
  // Far from every entry the kernel underflows: mu as for the empty database.
  e = db.Evaluate(Eigen::Vector3d(100, 0, 0));
  EXPECT_EQ(e.mu, 1.0);
  EXPECT_EQ(e.var, 0.5 * 0.25);  // (1 - N/U_N)^2 = 1/4
}

TEST(StrikingDatabase, BadDatabasesAreRefusedWithTheReasonAndTheOldOneStays) {
  StrikingDatabaseConfig cfg;
  cfg.capacity = 2;
  StrikingDatabase db(cfg);
  std::string why;
  ASSERT_TRUE(db.Set({{Eigen::Vector3d(-1.6, 0, 1), 0.7}}, &why));
  EXPECT_FALSE(db.Set(std::vector<StrikingEntry>(3), &why));
  EXPECT_EQ(why, "3 entries, more than U_N = 2");
  EXPECT_FALSE(db.Set({{Eigen::Vector3d(-1.6, NAN, 1), 0.7}}, &why));
  EXPECT_EQ(why, "entry 0 is not finite");
  EXPECT_FALSE(db.Set({{Eigen::Vector3d(-1.6, 0, 1), INFINITY}}, &why));
  EXPECT_EQ(db.size(), 1);
  EXPECT_EQ(db.entry(0).reward, 0.7);
  StrikingDatabaseConfig bad;
  bad.gamma = -0.1;  // 0 is allowed: no exploration (the ablation)
  EXPECT_THROW(StrikingDatabase{bad}, std::invalid_argument);
  bad.gamma = 0.0;
  EXPECT_NO_THROW(StrikingDatabase{bad});
}

StrikingPointSet Line(int n) {
  StrikingPointSet set;
  for (int j = 0; j < n; ++j) {
    StrikingPoint h;
    h.t = 0.01 * j;
    h.pos = Eigen::Vector3d(-1.6 - 0.01 * j, -0.4 + 0.8 * j / std::max(1, n - 1), 1.0);
    set.Push(h);
  }
  return set;
}

TEST(LearnedStrikingSelector, AFullDatabaseStrikesAtTheBestEstimateAndTiesGoToTheEarliest) {
  StrikingDatabaseConfig cfg;
  cfg.capacity = 3;
  LearnedStrikingSelector s(cfg, 5);
  std::string why;
  // N = U_N: sigma^2 = 0 everywhere, so the draw is mu and the choice is argmax mu (eq. 7).
  ASSERT_TRUE(s.database().Set({{Eigen::Vector3d(-1.6, -0.4, 1), 0.1}, {Eigen::Vector3d(-1.7, 0.1, 1), 0.9},
                                {Eigen::Vector3d(-1.8, 0.4, 1), 0.2}}, &why));
  const StrikingPointSet set = Line(41);
  StrikingPoint h;
  ASSERT_TRUE(s.Select(set, &h));
  int want = 0;
  double best = -1e9;
  for (int j = 0; j < set.size; ++j) {
    const double mu = DirectEstimate({s.database().entry(0), s.database().entry(1), s.database().entry(2)}, cfg,
                                     set.points[j].pos).mu;
    if (mu > best) best = mu, want = j;
  }
  EXPECT_EQ(s.last_choice().index, want);
  EXPECT_EQ(h.t, set.points[want].t);
  EXPECT_EQ(s.last_choice().draw, s.last_choice().estimate.mu);
  // Equal estimates everywhere (one entry far away, full): the earliest h.
  cfg.capacity = 1;
  LearnedStrikingSelector flat(cfg, 5);
  ASSERT_TRUE(flat.database().Set({{Eigen::Vector3d(50, 0, 0), 0.4}}, &why));
  ASSERT_TRUE(flat.Select(set, &h));
  EXPECT_EQ(flat.last_choice().index, 0);
  StrikingPointSet empty;
  EXPECT_FALSE(flat.Select(empty, &h));
}

TEST(LearnedStrikingSelector, ChoosesOnlyAmongPointsTheArmCanStillReach) {
  // With the reach bound just after the unbounded choice, eq. (7) runs over the later points
  // only; every point is still drawn for, so the stream after the Select is the same with and
  // without the bound.
  StrikingDatabaseConfig cfg;
  cfg.capacity = 10;  // not full: sigma^2 > 0, the draws matter
  std::string why;
  const std::vector<StrikingEntry> d = {{Eigen::Vector3d(-1.6, -0.4, 1), 0.9}, {Eigen::Vector3d(-1.9, 0.4, 1), 0.2}};
  LearnedStrikingSelector bounded(cfg, 9), free(cfg, 9);
  ASSERT_TRUE(bounded.database().Set(d, &why));
  ASSERT_TRUE(free.database().Set(d, &why));
  StrikingPointSet set = Line(31);
  StrikingPoint h;
  ASSERT_TRUE(free.Select(set, &h));
  const int k = free.last_choice().index + 1;  // the bound: just after the unbounded choice
  ASSERT_LT(k, set.size);
  set.t_reachable = set.points[k].t - 1e-12;
  ASSERT_TRUE(bounded.Select(set, &h));
  EXPECT_GE(bounded.last_choice().index, k);
  EXPECT_GE(h.t, set.t_reachable);
  // The argmax of the same draws over the reachable points, written out.
  common::Rng rng(9);
  std::vector<double> z(set.size);
  rng.Normals(z.data(), set.size);
  int want = k;
  double best = -1e9;
  for (int j = k; j < set.size; ++j) {
    const Direct e = DirectEstimate(d, cfg, set.points[j].pos);
    const double r = e.mu + std::sqrt(e.var) * z[j];
    if (r > best) best = r, want = j;
  }
  EXPECT_EQ(bounded.last_choice().index, want);
  EXPECT_NEAR(bounded.last_choice().draw, best, 1e-5);
  // Same stream afterwards: one more Select without the bound agrees in both.
  set.t_reachable = -std::numeric_limits<double>::infinity();
  StrikingPoint a, b;
  ASSERT_TRUE(bounded.Select(set, &a));
  ASSERT_TRUE(free.Select(set, &b));
  EXPECT_EQ(bounded.last_choice().index, free.last_choice().index);
  EXPECT_EQ(bounded.last_choice().draw, free.last_choice().draw);
  // No point reachable: the choice is over all of H, as without the bound.
  set.t_reachable = 1e9;
  LearnedStrikingSelector late(cfg, 9);
  ASSERT_TRUE(late.database().Set(d, &why));
  ASSERT_TRUE(late.Select(set, &h));
  LearnedStrikingSelector unbounded(cfg, 9);
  ASSERT_TRUE(unbounded.database().Set(d, &why));
  set.t_reachable = -std::numeric_limits<double>::infinity();
  ASSERT_TRUE(unbounded.Select(set, &h));
  EXPECT_EQ(late.last_choice().index, unbounded.last_choice().index);
}

TEST(LearnedStrikingSelector, DrawsFollowTheNormalOfEq2) {
  // One candidate: every Select draws R ~ N(mu, sigma^2); a Kolmogorov-Smirnov test, fixed seed.
  StrikingDatabaseConfig cfg;
  cfg.capacity = 10;
  cfg.gamma = 0.8;
  LearnedStrikingSelector s(cfg, 11);
  std::string why;
  ASSERT_TRUE(s.database().Set({{Eigen::Vector3d(-1.6, 0.05, 1.0), 0.2}, {Eigen::Vector3d(-1.62, -0.03, 1.02), 0.6}}, &why));
  const StrikingPointSet set = Line(1);
  const StrikingEstimate e = s.database().Evaluate(set.points[0].pos);
  ASSERT_GT(e.var, 0.01);
  const int n = 4000;
  std::vector<double> r(n);
  StrikingPoint h;
  for (int i = 0; i < n; ++i) {
    ASSERT_TRUE(s.Select(set, &h));
    r[i] = s.last_choice().draw;
  }
  std::sort(r.begin(), r.end());
  double d = 0;
  for (int i = 0; i < n; ++i) {
    const double F = 0.5 * std::erfc(-(r[i] - e.mu) / std::sqrt(2 * e.var));
    d = std::max({d, std::abs(F - static_cast<double>(i) / n), std::abs(F - static_cast<double>(i + 1) / n)});
  }
  EXPECT_LT(d, 1.36 / std::sqrt(n));  // KS at the 5 % level
}

}  // namespace
}  // namespace ttbot::prediction
