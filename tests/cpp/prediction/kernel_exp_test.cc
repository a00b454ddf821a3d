// ExpNonPositive (prediction/kernel_exp.h) against std::exp: within 2 ulp over [−708, 0], 0 below,
// and clamped above 0.
#include "prediction/kernel_exp.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <random>
#include <vector>

#include "support/ulps.h"

namespace ttbot::prediction {
namespace {

using test_support::Ulps;

TEST(KernelExpTest, WithinTwoUlpOfStdExp) {
  std::mt19937_64 rng(5);
  std::vector<double> x;
  std::uniform_real_distribution<double> wide(-708.0, 0.0), near(-5.0, 0.0);
  for (int i = 0; i < 200000; ++i) x.push_back(i % 2 ? wide(rng) : near(rng));
  for (double v : {0.0, -0.0, -1e-300, -0.5 * std::log(2.0), -std::log(2.0), -1.0, -707.999, -708.0}) x.push_back(v);
  std::vector<double> y = x;
  ExpNonPositive(y.data(), static_cast<int>(y.size()));
  int64_t worst = 0;
  for (std::size_t i = 0; i < x.size(); ++i) worst = std::max(worst, Ulps(y[i], std::exp(x[i])));
  EXPECT_LE(worst, 2);
  EXPECT_EQ(y[y.size() - 8], 1.0);  // exp(0)
}

TEST(KernelExpTest, BelowTheRangeIsZeroAndAboveZeroIsClamped) {
  std::vector<double> x = {-708.5, -745.0, -1e6, -std::numeric_limits<double>::infinity(), 3.0, 1e300};
  ExpNonPositive(x.data(), static_cast<int>(x.size()));
  EXPECT_EQ(x[0], 0.0);
  EXPECT_EQ(x[1], 0.0);
  EXPECT_EQ(x[2], 0.0);
  EXPECT_EQ(x[3], 0.0);
  EXPECT_EQ(x[4], 1.0);
  EXPECT_EQ(x[5], 1.0);
}

}  // namespace
}  // namespace ttbot::prediction
