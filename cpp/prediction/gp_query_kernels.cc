#include "prediction/gp_query_kernels.h"

#include "prediction/kernel_exp.h"

namespace ttbot::prediction::gp_kernels {

#if defined(__x86_64__) && defined(__GNUC__) && !defined(__clang__)
#define TTBOT_GP_CLONES __attribute__((target_clones("arch=x86-64-v4", "arch=x86-64-v3", "default")))
#else
#define TTBOT_GP_CLONES
#endif

// The matrix-vector products go four columns at a time: an axpy then stores y once per four
// columns (not once per column, each store waiting on the last), and a dot product keeps four
// sums in flight and reduces its vector lanes once per four columns.

namespace {

inline const double* Column(const double* A, int ld, int j) { return A + static_cast<long>(j) * ld; }

// s[k] = sum_{i < len} A(i, j + k) x[i], k < 4.
inline void FourDots(const double* A, int ld, int j, int len, const double* __restrict__ x, double s[4]) {
  const double *c0 = Column(A, ld, j), *c1 = c0 + ld, *c2 = c1 + ld, *c3 = c2 + ld;
  double s0 = 0.0, s1 = 0.0, s2 = 0.0, s3 = 0.0;
  for (int i = 0; i < len; ++i) {
    const double xi = x[i];
    s0 += c0[i] * xi;
    s1 += c1[i] * xi;
    s2 += c2[i] * xi;
    s3 += c3[i] * xi;
  }
  s[0] = s0;
  s[1] = s1;
  s[2] = s2;
  s[3] = s3;
}

inline double OneDot(const double* __restrict__ a, const double* __restrict__ b, int n) {
  double s = 0.0;
  for (int i = 0; i < n; ++i) s += a[i] * b[i];
  return s;
}

// y[i] += sign sum_j A(i, j) x[j] over the m rows, four columns at a time.
inline void AddTimes(const double* A, int ld, int m, int n, const double* __restrict__ x, double sign,
                     double* __restrict__ y) {
  int j = 0;
  for (; j + 4 <= n; j += 4) {
    const double *c0 = Column(A, ld, j), *c1 = c0 + ld, *c2 = c1 + ld, *c3 = c2 + ld;
    const double x0 = sign * x[j], x1 = sign * x[j + 1], x2 = sign * x[j + 2], x3 = sign * x[j + 3];
    for (int i = 0; i < m; ++i) y[i] += c0[i] * x0 + c1[i] * x1 + c2[i] * x2 + c3[i] * x3;
  }
  for (; j < n; ++j) {
    const double* c = Column(A, ld, j);
    const double xj = sign * x[j];
    for (int i = 0; i < m; ++i) y[i] += c[i] * xj;
  }
}

// out[j] = sum_{i < j} U(i, j) x[i]: the strict upper triangle's columns against x's head.
inline void StrictUpperDots(const double* U, int ld, int n, const double* __restrict__ x, double* __restrict__ out) {
  int j = 0;
  for (; j + 4 <= n; j += 4) {
    double s[4];
    FourDots(U, ld, j, j, x, s);  // the rows above all four columns' diagonals
    const double *c1 = Column(U, ld, j + 1), *c2 = c1 + ld, *c3 = c2 + ld;
    out[j] = s[0];
    out[j + 1] = s[1] + c1[j] * x[j];
    out[j + 2] = s[2] + c2[j] * x[j] + c2[j + 1] * x[j + 1];
    out[j + 3] = s[3] + c3[j] * x[j] + c3[j + 1] * x[j + 1] + c3[j + 2] * x[j + 2];
  }
  for (; j < n; ++j) out[j] = OneDot(Column(U, ld, j), x, j);
}

// out[i] = sum_k ((P(i, k) - x[k]) w[k])^2.
inline void Distances(const double* P, int ld, int n, int d, const double* __restrict__ x, const double* __restrict__ w,
                      double* __restrict__ out) {
  for (int i = 0; i < n; ++i) out[i] = 0.0;
  for (int k = 0; k < d; ++k) {
    const double* col = Column(P, ld, k);
    const double xk = x[k], wk = w[k];
    for (int i = 0; i < n; ++i) {
      const double e = (col[i] - xk) * wk;
      out[i] += e * e;
    }
  }
}

}  // namespace

TTBOT_GP_CLONES
void SquaredExponential(const double* P, int ld, int n, int d, const double* x, const double* w, double s2,
                        double* out) {
  Distances(P, ld, n, d, x, w, out);
  for (int i = 0; i < n; ++i) out[i] *= -0.5;
  ExpNonPositive(out, n);
  for (int i = 0; i < n; ++i) out[i] *= s2;
}

TTBOT_GP_CLONES
void WeightedSquaredDistances(const double* P, int ld, int n, int d, const double* x, const double* w, double* out) {
  Distances(P, ld, n, d, x, w, out);
}

TTBOT_GP_CLONES
void UpperTransposeTimes(const double* U, int ld, int n, const double* x, double* y) {
  StrictUpperDots(U, ld, n, x, y);
  for (int j = 0; j < n; ++j) y[j] += Column(U, ld, j)[j] * x[j];
}

TTBOT_GP_CLONES
void SubtractTimes(const double* A, int ld, int m, int n, const double* x, double* y) {
  AddTimes(A, ld, m, n, x, -1.0, y);
}

TTBOT_GP_CLONES
double Dot(const double* a, const double* b, int n) { return OneDot(a, b, n); }

TTBOT_GP_CLONES
void SubtractTransposeTimes(const double* A, int ld, int m, int n, const double* x, double* y) {
  int j = 0;
  for (; j + 4 <= n; j += 4) {
    double s[4];
    FourDots(A, ld, j, m, x, s);
    for (int k = 0; k < 4; ++k) y[j + k] -= s[k];
  }
  for (; j < n; ++j) y[j] -= OneDot(Column(A, ld, j), x, m);
}

TTBOT_GP_CLONES
void SymmetricTimes(const double* S, int ld, int n, const double* __restrict__ x, double* __restrict__ y) {
  for (int j = 0; j < n; ++j) y[j] = 0.0;
  for (int j = 0; j < n; ++j) {  // column j's strict upper part serves y[j] (a dot) and y[0..j) (an axpy)
    const double* col = Column(S, ld, j);
    const double xj = x[j];
    double s = 0.0;
    for (int i = 0; i < j; ++i) {
      s += col[i] * x[i];
      y[i] += col[i] * xj;
    }
    y[j] += s + col[j] * xj;
  }
}

TTBOT_GP_CLONES
double SymmetricQuadratic(const double* S, int ld, int n, const double* x, double* work) {
  StrictUpperDots(S, ld, n, x, work);  // work[j] = S(0..j-1, j) . x(0..j-1)
  double total = 0.0;
  for (int j = 0; j < n; ++j) total += x[j] * (2.0 * work[j] + Column(S, ld, j)[j] * x[j]);
  return total;
}

}  // namespace ttbot::prediction::gp_kernels
