// The vectorised Box–Muller transform (common/box_muller.h) against glibc's log, sin and cos, and
// Rng::Normals against Rng::Normal: the same uniforms in the same order, values within a few ulp.
#include "common/box_muller.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <random>
#include <vector>

#include "common/random.h"
#include "support/ulps.h"

namespace ttbot::common {
namespace {

using test_support::Ulps;

TEST(BoxMullerTest, LogWithinTwoUlpOfStdLogOnTheUnitInterval) {
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> unit(0.0, 1.0), exponent(-1022.0, 0.0);
  std::vector<double> x = {1.0, 0.5, 0.25, std::sqrt(0.5), std::nextafter(std::sqrt(0.5), 1.0),
                           std::nextafter(1.0, 0.0), 0x1.0p-53, 0x1.0p-1022, 0.7071067811865476, 0.99999999};
  for (int i = 0; i < 200000; ++i) {
    const double u = unit(rng);
    if (u > 0) x.push_back(u);
    x.push_back(std::exp2(exponent(rng)));  // every binade down to the smallest normal
  }
  int64_t worst = 0;
  for (double v : x) worst = std::max(worst, Ulps(BoxMullerLog(v), std::log(v)));
  EXPECT_LE(worst, 2);
  EXPECT_EQ(BoxMullerLog(1.0), 0.0);
}

TEST(BoxMullerTest, SinAndCosWithinTwoUlpOfGlibcAwayFromTheirZeros) {
  std::mt19937_64 rng(8);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  std::vector<double> phi;
  for (int i = 0; i < 200000; ++i) phi.push_back(2.0 * M_PI * unit(rng));
  for (int k = 0; k <= 8; ++k)  // the octant and quadrant boundaries and their neighbours
    for (double d : {-1e-12, 0.0, 1e-12}) phi.push_back(std::max(0.0, k * M_PI / 4 + d));
  int64_t worst = 0;
  double worst_abs = 0;
  for (double p : phi) {
    double s, c;
    BoxMullerSinCos(p, &s, &c);
    worst_abs = std::max({worst_abs, std::abs(s - std::sin(p)), std::abs(c - std::cos(p))});
    // Relative accuracy only where the value is not near a zero (there the absolute error counts).
    if (std::abs(std::sin(p)) > 1e-3) worst = std::max(worst, Ulps(s, std::sin(p)));
    if (std::abs(std::cos(p)) > 1e-3) worst = std::max(worst, Ulps(c, std::cos(p)));
  }
  EXPECT_LE(worst, 2);
  EXPECT_LE(worst_abs, 2.3e-16);
}

TEST(BoxMullerTest, NormalsDrawWhatNormalDrawsFromTheSameStream) {
  for (int n : {1, 2, 5, 64, 127, 128, 129, 256, 1000}) {
    Rng a(99), b(99);
    a.Normal();  // leave a spare pending in both, so Normals starts with it
    b.Normal();
    std::vector<double> got(n);
    a.Normals(got.data(), n);
    double worst = 0;
    for (int i = 0; i < n; ++i) worst = std::max(worst, std::abs(got[i] - b.Normal()) / std::max(1.0, std::abs(got[i])));
    EXPECT_LE(worst, 1e-15) << n;
    // The same spare is left, and the uniform streams are in step to the bit.
    EXPECT_NEAR(a.Normal(), b.Normal(), 1e-14) << n;
    EXPECT_EQ(a.NextU64(), b.NextU64()) << n;
  }
}

TEST(BoxMullerTest, NormalsHaveUnitVarianceAndZeroMean) {
  Rng rng(5);
  std::vector<double> z(200000);
  rng.Normals(z.data(), static_cast<int>(z.size()));
  double mean = 0, var = 0;
  for (double v : z) mean += v / z.size();
  for (double v : z) var += (v - mean) * (v - mean) / (z.size() - 1);
  EXPECT_NEAR(mean, 0.0, 4.0 / std::sqrt(z.size()));        // 4 standard errors
  EXPECT_NEAR(var, 1.0, 4.0 * std::sqrt(2.0 / z.size()));   // 4 standard errors of the variance
}

}  // namespace
}  // namespace ttbot::common
