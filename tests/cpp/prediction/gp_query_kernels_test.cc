// The GP query's products (prediction/gp_query_kernels.h) against Eigen's, at sizes that leave
// every remainder of their four-column steps (1 to 13, and the paper-scale 100 x 48), with a
// leading dimension larger than the rows (a view into a bigger matrix).
#include "prediction/gp_query_kernels.h"

#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <vector>

#include <Eigen/Core>

namespace ttbot::prediction::gp_kernels {
namespace {

constexpr double kTol = 1e-13;  // relative to the magnitude of the sum: reassociation only

struct Case {
  int m, n;
};
const Case kCases[] = {{1, 1}, {2, 3}, {3, 4}, {4, 5}, {6, 6}, {5, 7}, {8, 8}, {13, 9}, {7, 10}, {48, 100}, {100, 48}, {100, 100}};

class GpQueryKernels : public ::testing::Test {
 protected:
  std::mt19937_64 rng{7};
  std::normal_distribution<double> normal{0.0, 1.0};
  // An m x n block of a larger (m + 3) x n matrix: ld = m + 3.
  Eigen::MatrixXd Padded(int m, int n) {
    Eigen::MatrixXd p(m + 3, n);
    for (int j = 0; j < n; ++j)
      for (int i = 0; i < m + 3; ++i) p(i, j) = normal(rng);
    return p;
  }
  Eigen::VectorXd Vec(int n) {
    Eigen::VectorXd v(n);
    for (int i = 0; i < n; ++i) v[i] = normal(rng);
    return v;
  }
};

TEST_F(GpQueryKernels, ProductsEqualEigens) {
  for (const Case& c : kCases) {
    SCOPED_TRACE(::testing::Message() << c.m << " x " << c.n);
    const Eigen::MatrixXd P = Padded(c.m, c.n);
    const int ld = c.m + 3;
    const Eigen::MatrixXd A = P.topRows(c.m);
    const Eigen::VectorXd xn = Vec(c.n), xm = Vec(c.m), y0m = Vec(c.m), y0n = Vec(c.n);
    const double scale = std::sqrt(double(c.m) * c.n) + 1.0;

    Eigen::VectorXd y = y0m;
    SubtractTimes(P.data(), ld, c.m, c.n, xn.data(), y.data());
    EXPECT_LT((y - (y0m - A * xn)).cwiseAbs().maxCoeff(), kTol * scale);

    Eigen::VectorXd z = y0n;
    SubtractTransposeTimes(P.data(), ld, c.m, c.n, xm.data(), z.data());
    EXPECT_LT((z - (y0n - A.transpose() * xm)).cwiseAbs().maxCoeff(), kTol * scale);

    EXPECT_NEAR(Dot(xm.data(), y0m.data(), c.m), xm.dot(y0m), kTol * scale);
  }
}

TEST_F(GpQueryKernels, TrianglesReadOnlyTheirHalfAndEqualEigens) {
  for (const Case& c : kCases) {
    const int n = c.n, ld = n + 3;
    SCOPED_TRACE(::testing::Message() << n);
    Eigen::MatrixXd P = Padded(n, n);
    const Eigen::MatrixXd U = P.topRows(n).triangularView<Eigen::Upper>();
    const Eigen::MatrixXd S = U.selfadjointView<Eigen::Upper>();
    // What may not be read is poisoned: a read would make the result NaN.
    for (int j = 0; j < n; ++j)
      for (int i = j + 1; i < n + 3; ++i) P(i, j) = std::nan("");
    const Eigen::VectorXd x = Vec(n);
    const double scale = n + 1.0;

    Eigen::VectorXd y(n);
    UpperTransposeTimes(P.data(), ld, n, x.data(), y.data());
    EXPECT_LT((y - U.transpose() * x).cwiseAbs().maxCoeff(), kTol * scale);

    Eigen::VectorXd sy(n);
    SymmetricTimes(P.data(), ld, n, x.data(), sy.data());
    EXPECT_LT((sy - S * x).cwiseAbs().maxCoeff(), kTol * scale);

    std::vector<double> work(n);
    const double q = SymmetricQuadratic(P.data(), ld, n, x.data(), work.data());
    EXPECT_NEAR(q, x.dot(S * x), kTol * scale * scale);
  }
}

TEST_F(GpQueryKernels, KernelVectorsAndDistancesEqualTheirDefinitions) {
  for (const Case& c : kCases) {
    const int n = c.m, d = 15, ld = n + 3;
    SCOPED_TRACE(::testing::Message() << n);
    const Eigen::MatrixXd P = 0.4 * Padded(n, d);
    const Eigen::VectorXd x = 0.4 * Vec(d), w = Vec(d).cwiseAbs();
    std::vector<double> k(n), dist(n);
    SquaredExponential(P.data(), ld, n, d, x.data(), w.data(), 0.3, k.data());
    WeightedSquaredDistances(P.data(), ld, n, d, x.data(), w.data(), dist.data());
    for (int i = 0; i < n; ++i) {
      const Eigen::VectorXd diff = P.row(i).transpose() - x;
      const double want = 0.3 * std::exp(-0.5 * diff.cwiseProduct(w).squaredNorm());
      EXPECT_NEAR(k[i], want, 1e-14 * want);  // kernel_exp.h: within 2 ulp of std::exp; the sum reordered
      EXPECT_NEAR(dist[i], diff.cwiseProduct(w).squaredNorm(), 1e-13 * (1 + dist[i]));
    }
  }
}

}  // namespace
}  // namespace ttbot::prediction::gp_kernels
