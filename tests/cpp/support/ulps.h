#pragma once
// The distance in units in the last place between two doubles, for accuracy tests of ttbot's own
// elementary functions against glibc's.

#include <cstdint>
#include <cstring>

namespace ttbot::test_support {

/// Representable doubles between a and b of the same sign (their bit patterns are then ordered);
/// 0 for +0 against −0; INT64_MAX for any other sign difference.
inline int64_t Ulps(double a, double b) {
  int64_t ia, ib;
  std::memcpy(&ia, &a, 8);
  std::memcpy(&ib, &b, 8);
  if ((ia < 0) != (ib < 0)) return a == b ? 0 : INT64_MAX;
  return ia > ib ? ia - ib : ib - ia;
}

}  // namespace ttbot::test_support
