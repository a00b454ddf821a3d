#include "planning/quintic.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

namespace ttbot::planning {
namespace {

using Basis = Eigen::Matrix<double, 6, 1>;
using Mono = Eigen::Matrix<double, 6, 6>;

// Row k: the monomial coefficients (τ⁰ … τ⁵) of the Hermite basis function H_k.
const Mono& HermiteToMonomial() {
  static const Mono b = [] {
    Mono m;
    m << 1, 0, 0, -10, 15, -6,     //
        0, 1, 0, -6, 8, -3,        //
        0, 0, 0.5, -1.5, 1.5, -0.5,  //
        0, 0, 0, 10, -15, 6,       //
        0, 0, 0, -4, 7, -3,        //
        0, 0, 0, 0.5, -1, 0.5;
    return m;
  }();
  return b;
}

// H_k(τ), H'_k(τ), H''_k(τ) (derivatives with respect to τ).
void HermiteBasis(double s, Basis* h, Basis* dh, Basis* ddh) {
  const double s2 = s * s, s3 = s2 * s, s4 = s3 * s, s5 = s4 * s;
  if (h) *h << 1 - 10 * s3 + 15 * s4 - 6 * s5, s - 6 * s3 + 8 * s4 - 3 * s5,
      0.5 * (s2 - 3 * s3 + 3 * s4 - s5), 10 * s3 - 15 * s4 + 6 * s5, -4 * s3 + 7 * s4 - 3 * s5,
      0.5 * (s3 - 2 * s4 + s5);
  if (dh) *dh << -30 * s2 + 60 * s3 - 30 * s4, 1 - 18 * s2 + 32 * s3 - 15 * s4,
      0.5 * (2 * s - 9 * s2 + 12 * s3 - 5 * s4), 30 * s2 - 60 * s3 + 30 * s4,
      -12 * s2 + 28 * s3 - 15 * s4, 0.5 * (3 * s2 - 8 * s3 + 5 * s4);
  if (ddh) *ddh << -60 * s + 180 * s2 - 120 * s3, -36 * s + 96 * s2 - 60 * s3,
      0.5 * (2 - 18 * s + 36 * s2 - 20 * s3), 60 * s - 180 * s2 + 120 * s3,
      -24 * s + 84 * s2 - 60 * s3, 0.5 * (6 * s - 24 * s2 + 20 * s3);
}

// Real roots of a x² + b x + c in the open interval (0, 1), ascending; returns how many.
int QuadraticRootsInUnit(double a, double b, double c, double roots[2]) {
  double r[2];
  int n = 0;
  if (a == 0.0) {
    if (b != 0.0) r[n++] = -c / b;
  } else {
    const double disc = b * b - 4 * a * c;
    if (disc >= 0.0) {
      // Cancellation-free form: q = −(b + sign(b) √disc) / 2, roots q / a and c / q.
      const double q = -0.5 * (b + std::copysign(std::sqrt(disc), b));
      r[n++] = q / a;
      if (q != 0.0) r[n++] = c / q;
    }
  }
  int m = 0;
  for (int i = 0; i < n; ++i)
    if (r[i] > 0.0 && r[i] < 1.0) roots[m++] = r[i];
  if (m == 2 && roots[0] > roots[1]) std::swap(roots[0], roots[1]);
  return m;
}

// Root of the monotone cubic f(x) = c0 + c1 x + c2 x² + c3 x³ on [lo, hi] with f(lo) f(hi) ≤ 0:
// Newton steps kept inside the shrinking bracket, bisection when a step leaves it.
double MonotoneCubicRoot(const double c[4], double lo, double hi) {
  auto f = [c](double x) { return ((c[3] * x + c[2]) * x + c[1]) * x + c[0]; };
  auto df = [c](double x) { return (3 * c[3] * x + 2 * c[2]) * x + c[1]; };
  double flo = f(lo);
  if (flo == 0.0) return lo;
  double x = 0.5 * (lo + hi);
  for (int it = 0; it < 100; ++it) {
    const double fx = f(x);
    if (fx == 0.0) return x;
    if ((fx < 0) == (flo < 0)) lo = x, flo = fx; else hi = x;
    const double d = df(x);
    double next = d != 0.0 ? x - fx / d : 0.5 * (lo + hi);
    if (!(next > lo && next < hi)) next = 0.5 * (lo + hi);
    if (std::abs(next - x) <= 1e-16 * (1.0 + std::abs(x)) || hi - lo <= 1e-16) return next;
    x = next;
  }
  return x;
}

// Sums of the absolute monomial coefficients of H'_k and H''_k (bounds of |H'_k|, |H''_k| on
// [0, 1]), for the rounding allowance of Peaks().
constexpr double kAbsSumDh[6] = {120, 66, 14, 120, 55, 8};
constexpr double kAbsSumDdh[6] = {360, 192, 38, 360, 168, 25};
// A few dozen roundings per value: the basis or the monomial coefficients, Horner, the dot
// product and the scaling by 1/T^n, each bounded by ε Σ_k |p_k| · (abs sum of H_k^(n)).
constexpr double kRoundingUlps = 32.0;

}  // namespace

Quintic::Quintic() : Quintic(JointState{}, JointState{}, 1.0) {}

Quintic::Quintic(const JointState& start, const JointState& end, double duration)
    : start_(start), end_(end), duration_(duration) {
  if (!(duration > 0.0) || !std::isfinite(duration))
    throw std::invalid_argument("Quintic: duration must be finite and > 0");
  const double t = duration, t2 = t * t;
  p_.col(0) = start.q;
  p_.col(1) = start.qd * t;
  p_.col(2) = start.qdd * t2;
  p_.col(3) = end.q;
  p_.col(4) = end.qd * t;
  p_.col(5) = end.qdd * t2;
  mono_.noalias() = p_ * HermiteToMonomial();
}

void Quintic::Evaluate(double t, JointVector* q, JointVector* qd, JointVector* qdd) const {
  if (!(t >= 0.0 && t <= duration_)) {
    // Outside [0, T] (or NaN): a standing reference at the nearer boundary (header comment).
    if (q) *q = t > duration_ ? end_.q : start_.q;
    if (qd) qd->setZero();
    if (qdd) qdd->setZero();
    return;
  }
  const double s = t / duration_;
  Basis h, dh, ddh;
  HermiteBasis(s, q ? &h : nullptr, qd ? &dh : nullptr, qdd ? &ddh : nullptr);
  if (q) q->noalias() = p_ * h;
  if (qd) qd->noalias() = (p_ * dh) / duration_;
  if (qdd) qdd->noalias() = (p_ * ddh) / (duration_ * duration_);
}

JointState Quintic::At(double t) const {
  JointState s;
  Evaluate(t, &s.q, &s.qd, &s.qdd);
  return s;
}

QuinticPeaks Quintic::Peaks() const {
  QuinticPeaks out;
  const double t = duration_, t2 = t * t;
  for (int j = 0; j < kDof; ++j) {
    const auto m = mono_.row(j);
    // In τ: q̇ T = Σ k m_k τ^(k−1), q̈ T² = A(τ) (cubic), jerk T³ = J(τ) (quadratic).
    const double a[4] = {2 * m(2), 6 * m(3), 12 * m(4), 20 * m(5)};
    auto vel = [&](double s) { return (((5 * m(5) * s + 4 * m(4)) * s + 3 * m(3)) * s + 2 * m(2)) * s + m(1); };
    auto acc = [&](double s) { return ((a[3] * s + a[2]) * s + a[1]) * s + a[0]; };

    double jerk_roots[2];
    const int nj = QuadraticRootsInUnit(60 * m(5), 24 * m(4), 6 * m(3), jerk_roots);

    // |q̈|: the ends (exact boundary values) and the jerk's roots.
    double best_a = std::abs(start_.qdd[j]), best_a_s = 0.0;
    if (std::abs(end_.qdd[j]) > best_a) best_a = std::abs(end_.qdd[j]), best_a_s = 1.0;
    for (int i = 0; i < nj; ++i) {
      const double v = std::abs(acc(jerk_roots[i])) / t2;
      if (v > best_a) best_a = v, best_a_s = jerk_roots[i];
    }

    // |q̇|: the ends and the roots of q̈, one per monotone piece of q̈ between jerk roots.
    double best_v = std::abs(start_.qd[j]), best_v_s = 0.0;
    if (std::abs(end_.qd[j]) > best_v) best_v = std::abs(end_.qd[j]), best_v_s = 1.0;
    double knots[4] = {0.0, 0.0, 0.0, 1.0};
    int nk = 1;
    for (int i = 0; i < nj; ++i) knots[nk++] = jerk_roots[i];
    knots[nk++] = 1.0;
    for (int i = 0; i + 1 < nk; ++i) {
      const double lo = knots[i], hi = knots[i + 1];
      const double flo = acc(lo), fhi = acc(hi);
      if ((flo > 0 && fhi > 0) || (flo < 0 && fhi < 0)) continue;
      const double s = MonotoneCubicRoot(a, lo, hi);
      const double v = std::abs(vel(s)) / t;
      if (v > best_v) best_v = v, best_v_s = s;
    }
    // Rounded up by a bound on the rounding of both this and Evaluate(), so that no evaluated
    // state exceeds the peak (a constant-velocity plan evaluates to q̈ ~ 1e-14, not 0).
    double scale_v = 0.0, scale_a = 0.0;
    for (int k = 0; k < 6; ++k) {
      scale_v += std::abs(p_(j, k)) * kAbsSumDh[k];
      scale_a += std::abs(p_(j, k)) * kAbsSumDdh[k];
    }
    const double eps = std::numeric_limits<double>::epsilon() * kRoundingUlps;
    out.velocity[j] = best_v + eps * scale_v / t;
    out.velocity_time[j] = best_v_s * t;
    out.acceleration[j] = best_a + eps * scale_a / t2;
    out.acceleration_time[j] = best_a_s * t;
  }
  return out;
}

}  // namespace ttbot::planning
