// KernelRatioSums (prediction/kernel_ratio_sums.h) against the sums done directly in long double,
// for every lane count this CPU runs: mu within its stated rounding bound, log_max to rounding,
// batches of any size, and the far and bad cases.
#include "prediction/kernel_ratio_sums.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <random>
#include <stdexcept>
#include <vector>

namespace ttbot::prediction {
namespace {

struct Points {
  std::vector<double> x, y, z;
  void Add(double a, double b, double c) {
    x.push_back(a);
    y.push_back(b);
    z.push_back(c);
  }
  int size() const { return static_cast<int>(x.size()); }
};

struct Answer {
  std::vector<double> mu, log_max;
};

Answer Sums(const Points& entries, const std::vector<double>& reward, const Points& q, int lanes) {
  const KernelEntries e{entries.x.data(), entries.y.data(), entries.z.data(), reward.data(), entries.size()};
  std::vector<double> scratch(KernelScratchSize(entries.size()));
  Answer a{std::vector<double>(q.size(), NAN), std::vector<double>(q.size(), NAN)};
  KernelRatioSums(e, q.x.data(), q.y.data(), q.z.data(), q.size(), scratch.data(), a.mu.data(), a.log_max.data(),
                  lanes);
  return a;
}

// The same sums, written out in long double.
Answer Direct(const Points& entries, const std::vector<double>& reward, const Points& q) {
  Answer a;
  for (int j = 0; j < q.size(); ++j) {
    std::vector<long double> g(entries.size());
    for (int i = 0; i < entries.size(); ++i) {
      const long double dx = static_cast<long double>(q.x[j]) - entries.x[i], dy = static_cast<long double>(q.y[j]) - entries.y[i],
                        dz = static_cast<long double>(q.z[j]) - entries.z[i];
      g[i] = -(dx * dx + dy * dy + dz * dz);
    }
    const long double max = *std::max_element(g.begin(), g.end());
    long double sum = 0, weighted = 0;
    for (int i = 0; i < entries.size(); ++i) {
      const long double r = std::exp(g[i] - max);
      sum += r;
      weighted += r * reward[i];
    }
    a.mu.push_back(static_cast<double>(weighted / sum));
    a.log_max.push_back(static_cast<double>(max));
  }
  return a;
}

std::vector<int> Lanes() {
  std::vector<int> out;
  for (int l : {2, 4, 8})
    if (KernelLanesSupported(l)) out.push_back(l);
  return out;
}

// Striking positions of ttbot's forehand side scaled by sqrt(s/2) for a 10 cm kernel (s = 100 / m²).
Points RandomScaled(int n, std::mt19937_64* rng) {
  std::uniform_real_distribution<double> x(-1.9, -1.3), y(-0.8, 0.8), z(0.8, 1.3);
  const double k = std::sqrt(50.0);
  Points p;
  for (int i = 0; i < n; ++i) p.Add(k * x(*rng), k * y(*rng), k * z(*rng));
  return p;
}

TEST(KernelRatioSums, EveryLaneCountRunsHereAndTheDefaultIsOneOfThem) {
  const std::vector<int> lanes = Lanes();
  ASSERT_FALSE(lanes.empty());
  EXPECT_NE(std::find(lanes.begin(), lanes.end(), KernelLanesDefault()), lanes.end());
#if defined(__x86_64__) && defined(__GNUC__) && !defined(__clang__)
  if (__builtin_cpu_supports("x86-64-v4")) EXPECT_EQ(KernelLanesDefault(), 8);  // the fastest is picked
#endif
}

TEST(KernelRatioSums, EqualsTheLongDoubleSumsWithinTheRoundingBound) {
  std::mt19937_64 rng(11);
  std::uniform_real_distribution<double> reward(-0.75, 0.75);
  for (int lanes : Lanes())
    for (int n : {1, 7, 16, 17, 99, 1000})
      for (int m : {1, 5, 16, 17, 256}) {
        const Points entries = RandomScaled(n, &rng), q = RandomScaled(m, &rng);
        std::vector<double> r(n);
        for (double& v : r) v = reward(rng);
        const Answer got = Sums(entries, r, q, lanes), want = Direct(entries, r, q);
        double worst = 0;
        for (int j = 0; j < m; ++j) {
          worst = std::max(worst, std::abs(got.mu[j] - want.mu[j]));
          EXPECT_NEAR(got.log_max[j], want.log_max[j], 1e-13 * std::abs(want.log_max[j]) + 1e-300)
              << "lanes " << lanes << " n " << n << " m " << m << " j " << j;
        }
        // The typical bound of the header (2e-6 of max |R|); about 2e-7 is what it does.
        EXPECT_LE(worst, 2e-6 * 0.75) << "lanes " << lanes << " n " << n << " m " << m;
        if (n == 1)
          for (int j = 0; j < m; ++j) EXPECT_EQ(got.mu[j], static_cast<double>(static_cast<float>(r[0])));
      }
}

TEST(KernelRatioSums, TheWorstCaseStaysInsideItsBound) {
  // One entry at the query and 10 000 at distance² 10: together the small ratios e^-10 weigh half as
  // much as the near one, and each carries the float rounding of its argument and of 16-entry sums.
  Points entries, q;
  q.Add(0, 0, 0);
  entries.Add(0, 0, 0);
  std::vector<double> r = {1.0};
  std::mt19937_64 rng(2);
  std::normal_distribution<double> dir(0, 1);
  for (int i = 0; i < 10000; ++i) {
    const double a = dir(rng), b = dir(rng), c = dir(rng), s = std::sqrt(10.0 / (a * a + b * b + c * c));
    entries.Add(a * s, b * s, c * s);
    r.push_back(-1.0);
  }
  for (int lanes : Lanes()) {
    const Answer got = Sums(entries, r, q, lanes), want = Direct(entries, r, q);
    EXPECT_NEAR(got.mu[0], want.mu[0], 2e-6) << lanes;
    EXPECT_NEAR(got.log_max[0], 0.0, 1e-15);
  }
}

TEST(KernelRatioSums, RatiosBelowEToTheMinus87AreZeroAndLaneCountsAgree) {
  // Two entries: the near one's reward is the answer unless the far one's ratio counts.
  Points entries, q;
  entries.Add(0, 0, 0);
  entries.Add(0, 0, 9.4);  // distance² 88.4 from the first: ratio e^-88.4 from a query at it
  const std::vector<double> r = {0.25, -0.5};
  for (int j = 0; j < 40; ++j) q.Add(0, 0, 0.01 * j);
  std::vector<Answer> all;
  for (int lanes : Lanes()) {
    const Answer got = Sums(entries, r, q, lanes), want = Direct(entries, r, q);
    EXPECT_EQ(got.mu[0], 0.25) << lanes;  // the far ratio is below e^-87: exactly 0
    for (int j = 0; j < q.size(); ++j) EXPECT_NEAR(got.mu[j], want.mu[j], 1e-6) << lanes << " " << j;
    all.push_back(got);
  }
  for (std::size_t k = 1; k < all.size(); ++k)
    for (int j = 0; j < q.size(); ++j) {
      EXPECT_NEAR(all[k].mu[j], all[0].mu[j], 1e-6);
      EXPECT_EQ(all[k].log_max[j], all[0].log_max[j]);
    }
}

TEST(KernelRatioSums, BadArgumentsAreRefused) {
  Points entries, q;
  entries.Add(0, 0, 0);
  q.Add(0, 0, 0);
  const std::vector<double> r = {0.0};
  EXPECT_FALSE(KernelLanesSupported(3));
  EXPECT_THROW(Sums(entries, r, q, 3), std::invalid_argument);
  const Points none;
  EXPECT_THROW(Sums(none, {}, q, 0), std::invalid_argument);
  const Answer zero = Sums(entries, r, Points{}, 0);  // no queries: nothing written, no error
  EXPECT_TRUE(zero.mu.empty());
}

}  // namespace
}  // namespace ttbot::prediction
