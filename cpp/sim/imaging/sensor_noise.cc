#include "sim/imaging/sensor_noise.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace ttbot::sim {

SensorNoise::SensorNoise(double sigma, double gain_drift_per_sqrt_s, double gain_limit, uint64_t seed)
    : rng_(seed), bank_(kBankSize + kMaxRun), drift_(gain_drift_per_sqrt_s), limit_(gain_limit) {
  if (!(sigma >= 0)) throw std::invalid_argument("SensorNoise: sigma must be >= 0");
  for (auto& b : bank_) b = static_cast<int8_t>(std::clamp(std::lround(rng_.Normal(0.0, sigma)), -127L, 127L));
}

const int8_t* SensorNoise::Samples(int n) {
  const auto start = static_cast<int>(rng_.NextU64() % static_cast<uint64_t>(kBankSize));
  (void)n;  // the bank has kMaxRun spare samples past kBankSize
  return bank_.data() + start;
}

double SensorNoise::AdvanceGain(double dt) {
  constexpr double kTau = 2.0;  // [s] the gain returns to 1 on this time scale
  if (dt > 0) {
    gain_ = 1.0 + (gain_ - 1.0) * std::exp(-dt / kTau) + drift_ * std::sqrt(dt) * rng_.Normal();
    gain_ = std::clamp(gain_, 1.0 - limit_, 1.0 + limit_);
  }
  return gain_;
}

}  // namespace ttbot::sim
