#pragma once
// Bit-level helpers of the branch-free elementary functions (common/box_muller.h,
// prediction/kernel_exp.h): a double's bits and back, and the constants their range reductions
// share.

#include <cstdint>
#include <cstring>

namespace ttbot::common {

inline int64_t Bits(double v) {
  int64_t b;
  std::memcpy(&b, &v, sizeof b);
  return b;
}
inline double FromBits(int64_t b) {
  double v;
  std::memcpy(&v, &b, sizeof v);
  return v;
}

/// ln 2 in two parts (fdlibm's split): k · kLn2Hi is exact for |k| < 2^20.
constexpr double kLn2Hi = 6.93147180369123816490e-01;
constexpr double kLn2Lo = 1.90821492927058770002e-10;
/// 1.5 · 2^52: x + kRoundToInt − kRoundToInt is x rounded to an integer (|x| < 2^51), and the low
/// bits of x + kRoundToInt hold that integer.
constexpr double kRoundToInt = 6755399441055744.0;

}  // namespace ttbot::common
