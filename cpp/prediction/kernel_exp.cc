#include "prediction/kernel_exp.h"

#include <algorithm>
#include <cstdint>

#include "common/float_bits.h"

namespace ttbot::prediction {
namespace {

using common::Bits;
using common::FromBits;
using common::kLn2Hi;
using common::kLn2Lo;
constexpr double kLog2e = 1.4426950408889634074;
constexpr double kRound = common::kRoundToInt;
constexpr double kLowest = -708.0;  // 2^n stays normal (n ≥ −1022)

// exp(x) for one x (the loops below inline it, and vectorise it with its callers' loop).
inline double ExpOne(double x_i) {
  const int64_t round_bits = Bits(kRound);
  const double v = std::max(std::min(x_i, 0.0), kLowest);
  const double t = v * kLog2e + kRound;  // n + 1.5 · 2^52, n = round(v log2 e)
  const double k = t - kRound;
  const int64_t k_int = Bits(t) - round_bits;
  const double r = (v - k * kLn2Hi) - k * kLn2Lo;
  // e^r = Σ_{j ≤ 12} r^j / j!, by Horner.
  double p = 1.0 / 479001600.0;
  p = p * r + 1.0 / 39916800.0;
  p = p * r + 1.0 / 3628800.0;
  p = p * r + 1.0 / 362880.0;
  p = p * r + 1.0 / 40320.0;
  p = p * r + 1.0 / 5040.0;
  p = p * r + 1.0 / 720.0;
  p = p * r + 1.0 / 120.0;
  p = p * r + 1.0 / 24.0;
  p = p * r + 1.0 / 6.0;
  p = p * r + 0.5;
  p = p * r + 1.0;
  p = p * r + 1.0;
  const double e = p * FromBits((k_int + 1023) << 52);  // · 2^n
  return x_i >= kLowest ? e : 0.0;
}

}  // namespace

#if defined(__x86_64__) && defined(__GNUC__) && !defined(__clang__)
#define TTBOT_KERNEL_CLONES __attribute__((target_clones("arch=x86-64-v4", "arch=x86-64-v3", "default")))
#else
#define TTBOT_KERNEL_CLONES
#endif

TTBOT_KERNEL_CLONES
void ExpNonPositive(double* x, int n) {
  for (int i = 0; i < n; ++i) x[i] = ExpOne(x[i]);
}

}  // namespace ttbot::prediction
