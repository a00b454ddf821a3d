#include "common/box_muller.h"

#include <cmath>
#include <cstdint>

#include "common/float_bits.h"

namespace ttbot::common {
namespace {

constexpr double kPio2Hi = 1.57079632673412561417e+00;  // π/2 in two parts: n · kPio2Hi is exact
constexpr double kPio2Lo = 6.07710050650619224932e-11;
constexpr double kSqrt2 = 1.41421356237309504880;
constexpr double kTwoPow52 = 4503599627370496.0;
constexpr double kRound = kRoundToInt;

__attribute__((always_inline)) inline double Log(double x) {
  const int64_t bits = Bits(x);
  const int64_t biased = (bits >> 52) & 0x7ff;
  double m = FromBits((bits & 0x000fffffffffffffLL) | 0x3ff0000000000000LL);  // ∈ [1, 2)
  // The exponent as a double without an int → double conversion: 2^52 + biased, minus 2^52.
  double e = FromBits(Bits(kTwoPow52) | biased) - kTwoPow52 - 1023.0;
  const bool high = m >= kSqrt2;
  m = high ? 0.5 * m : m;  // ∈ [√½, √2)
  e = high ? e + 1.0 : e;
  const double s = (m - 1.0) / (m + 1.0), s2 = s * s;
  // ln m = 2 atanh s = 2 s Σ_{k ≤ 11} s^{2k} / (2k + 1)
  double p = 1.0 / 23.0;
  p = p * s2 + 1.0 / 21.0;
  p = p * s2 + 1.0 / 19.0;
  p = p * s2 + 1.0 / 17.0;
  p = p * s2 + 1.0 / 15.0;
  p = p * s2 + 1.0 / 13.0;
  p = p * s2 + 1.0 / 11.0;
  p = p * s2 + 1.0 / 9.0;
  p = p * s2 + 1.0 / 7.0;
  p = p * s2 + 1.0 / 5.0;
  p = p * s2 + 1.0 / 3.0;
  const double ln_m = 2.0 * s + 2.0 * s * s2 * p;
  return e * kLn2Hi + (e * kLn2Lo + ln_m);
}

__attribute__((always_inline)) inline void SinCos(double phi, double* sin_out, double* cos_out) {
  const double t = phi * (1.0 / kPio2Hi) + kRound;
  const double n = t - kRound;
  const int64_t quadrant = (Bits(t) - Bits(kRound)) & 3;
  const double y = (phi - n * kPio2Hi) - n * kPio2Lo, y2 = y * y;  // |y| ≤ π/4
  double ps = -1.0 / 355687428096000.0;  // −1/17!
  ps = ps * y2 + 1.0 / 1307674368000.0;
  ps = ps * y2 - 1.0 / 6227020800.0;
  ps = ps * y2 + 1.0 / 39916800.0;
  ps = ps * y2 - 1.0 / 362880.0;
  ps = ps * y2 + 1.0 / 5040.0;
  ps = ps * y2 - 1.0 / 120.0;
  ps = ps * y2 + 1.0 / 6.0;
  const double s = y - y * y2 * ps;
  double pc = 1.0 / 20922789888000.0;  // 1/16!
  pc = pc * y2 - 1.0 / 87178291200.0;
  pc = pc * y2 + 1.0 / 479001600.0;
  pc = pc * y2 - 1.0 / 3628800.0;
  pc = pc * y2 + 1.0 / 40320.0;
  pc = pc * y2 - 1.0 / 720.0;
  pc = pc * y2 + 1.0 / 24.0;
  const double c = (1.0 - 0.5 * y2) + y2 * y2 * pc;
  // φ = nπ/2 + y: quadrant 0 (s, c), 1 (c, −s), 2 (−s, −c), 3 (−c, s) for (sin, cos).
  const bool swap = quadrant & 1;
  const double sin_abs = swap ? c : s, cos_abs = swap ? s : c;
  *sin_out = quadrant >= 2 ? -sin_abs : sin_abs;
  *cos_out = (quadrant == 1 || quadrant == 2) ? -cos_abs : cos_abs;
}

}  // namespace

#if defined(__x86_64__) && defined(__GNUC__) && !defined(__clang__)
#define TTBOT_BOX_MULLER_CLONES __attribute__((target_clones("arch=x86-64-v4", "arch=x86-64-v3", "default")))
#else
#define TTBOT_BOX_MULLER_CLONES
#endif

TTBOT_BOX_MULLER_CLONES
void BoxMuller(const double* u1, const double* u2, int n, double* z1, double* z2) {
  for (int i = 0; i < n; ++i) {
    const double r = std::sqrt(-2.0 * Log(u1[i]));
    const double phi = 2.0 * M_PI * u2[i];  // as Rng::Normal writes it
    double s, c;
    SinCos(phi, &s, &c);
    z1[i] = r * c;
    z2[i] = r * s;
  }
}

double BoxMullerLog(double x) { return Log(x); }
void BoxMullerSinCos(double phi, double* s, double* c) { SinCos(phi, s, c); }

}  // namespace ttbot::common
