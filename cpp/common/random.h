#pragma once
// A small deterministic random number generator: xoshiro256** (Blackman & Vigna 2018) seeded
// through splitmix64, with uniform and normal draws written here (not <random>'s
// distributions) so that a seed gives the same stream on every standard library (Normal uses
// std::log/sin/cos, which agree to the last bit on glibc; other libms may differ by an ulp).
// Not thread-safe; one Rng per consumer. Allocation-free.

#include <algorithm>
#include <cmath>
#include <cstdint>

#include "common/box_muller.h"

namespace ttbot::common {

class Rng {
 public:
  /// Seeds the 256-bit state from `seed` with splitmix64 (the seeding its authors recommend;
  /// it never yields the all-zero state).
  explicit Rng(uint64_t seed) {
    uint64_t x = seed;
    for (auto& s : s_) s = SplitMix64(&x);
  }

  /// Next raw 64-bit output of xoshiro256**.
  uint64_t NextU64() {
    const uint64_t result = Rotl(s_[1] * 5, 7) * 9;
    const uint64_t t = s_[1] << 17;
    s_[2] ^= s_[0];
    s_[3] ^= s_[1];
    s_[1] ^= s_[2];
    s_[0] ^= s_[3];
    s_[2] ^= t;
    s_[3] = Rotl(s_[3], 45);
    return result;
  }

  /// Uniform in [0, 1): the top 53 bits as a double.
  double Uniform01() { return static_cast<double>(NextU64() >> 11) * 0x1.0p-53; }

  /// Uniform in [lo, hi).
  double Uniform(double lo, double hi) { return lo + (hi - lo) * Uniform01(); }

  /// Normal(mean, stddev) by the Box–Muller transform; the second variate of each pair is
  /// kept for the next call.
  double Normal(double mean = 0.0, double stddev = 1.0) {
    if (has_spare_) {
      has_spare_ = false;
      return mean + stddev * spare_;
    }
    // 1 - U is in (0, 1], so the logarithm is finite.
    const double u1 = 1.0 - Uniform01();
    const double u2 = Uniform01();
    const double r = std::sqrt(-2.0 * std::log(u1));
    const double phi = 2.0 * M_PI * u2;
    spare_ = r * std::sin(phi);
    has_spare_ = true;
    return mean + stddev * r * std::cos(phi);
  }

  /// n successive standard normal draws into out[0..n): the same uniforms, in the same order, as
  /// n calls of Normal() (a pending spare first; an odd last pair's second variate becomes the
  /// spare), through the vectorised transform of common/box_muller.h, so each value is within a
  /// few ulp of what Normal() would give, at about a tenth of its cost. Allocation-free.
  void Normals(double* out, int n) {
    int k = 0;
    if (n > 0 && has_spare_) {
      out[k++] = spare_;
      has_spare_ = false;
    }
    constexpr int kChunk = 64;
    double u1[kChunk], u2[kChunk], z1[kChunk], z2[kChunk];
    while (k < n) {
      const int pairs = std::min(kChunk, (n - k + 1) / 2);
      for (int i = 0; i < pairs; ++i) {
        u1[i] = 1.0 - Uniform01();  // as Normal(): in (0, 1]
        u2[i] = Uniform01();
      }
      BoxMuller(u1, u2, pairs, z1, z2);
      for (int i = 0; i < pairs; ++i) {
        out[k++] = z1[i];
        if (k < n) {
          out[k++] = z2[i];
        } else {
          spare_ = z2[i];
          has_spare_ = true;
        }
      }
    }
  }

 private:
  static uint64_t Rotl(uint64_t x, int k) { return (x << k) | (x >> (64 - k)); }
  static uint64_t SplitMix64(uint64_t* x) {
    uint64_t z = (*x += 0x9e3779b97f4a7c15ULL);
    z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ULL;
    z = (z ^ (z >> 27)) * 0x94d049bb133111ebULL;
    return z ^ (z >> 31);
  }

  uint64_t s_[4];
  double spare_ = 0.0;
  bool has_spare_ = false;
};

}  // namespace ttbot::common
