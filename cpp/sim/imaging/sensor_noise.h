#pragma once
// A camera sensor's temporal misbehaviour, made cheap enough for a 200 fps realtime loop:
//
//   read noise  additive N(0, σ²) per channel. A bank of 2^18 Gaussian samples (int8, drawn
//               once) is read from a fresh random offset for each row segment that changes, so
//               no Gaussian is drawn per pixel and nothing allocates after construction.
//   gain        the auto-exposure's gain g drifts as a mean-reverting random walk
//                 g ← 1 + (g − 1) e^(−dt/τ) + σ_g √dt ξ,   clamped to |g − 1| ≤ limit,
//               so images get slowly brighter and darker (τ = 2 s).
// Not thread-safe; one per camera.

#include <array>
#include <cstdint>
#include <vector>

#include "common/random.h"

namespace ttbot::sim {

class SensorNoise {
 public:
  static constexpr int kBankSize = 1 << 18;
  static constexpr int kMaxRun = 4096;  ///< longest segment Samples() hands out [bytes]

  SensorNoise(double sigma, double gain_drift_per_sqrt_s, double gain_limit, uint64_t seed);

  /// `n` ≤ kMaxRun noise samples [DN] starting at a random place in the bank.
  const int8_t* Samples(int n);
  /// Advances the gain's random walk by dt [s] and returns it.
  double AdvanceGain(double dt);
  double gain() const { return gain_; }
  /// Uniform in [0, 1) from this sensor's stream (frame drops).
  double Uniform01() { return rng_.Uniform01(); }

 private:
  common::Rng rng_;
  std::vector<int8_t> bank_;
  double gain_ = 1.0, drift_, limit_;
};

}  // namespace ttbot::sim
