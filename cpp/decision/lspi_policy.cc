#include "decision/lspi_policy.h"

#include <cmath>
#include <stdexcept>
#include <string>

namespace ttbot::decision {
namespace {

void Require(bool ok, const std::string& what) {
  if (!ok) throw std::invalid_argument("LspiPolicy: " + what);
}

std::string At(const char* name, int i) { return std::string(name) + "[" + std::to_string(i) + "]"; }

}  // namespace

LspiPolicy::LspiPolicy(const LspiPolicyModel& m, uint64_t seed) : rng_(seed) {
  n_ = m.n_state();
  K_ = m.n_centres();
  Require(n_ >= 1 && n_ <= kDecisionStateSize,
          "n_state " + std::to_string(n_) + " is out of range [1, " + std::to_string(kDecisionStateSize) + "]");
  Require(K_ >= 1, "no centres");
  Require(m.offset.size() == n_ && m.scale.size() == n_ && m.centres.cols() == n_,
          "offset, scale and centres must have n_state = " + std::to_string(n_) + " columns");
  Require(m.weights.size() == kNumActions * K_ + 2, "weights has " + std::to_string(m.weights.size()) +
                                                        " entries, 4K + 2 = " + std::to_string(kNumActions * K_ + 2));
  std::array<bool, kDecisionStateSize> used{};
  for (int i = 0; i < n_; ++i) {
    const int j = m.state_index[i];
    Require(j >= 0 && j < kDecisionStateSize, At("state_index", i) + " is " + std::to_string(j) +
                                                  ", not an entry of the decision state (0.." +
                                                  std::to_string(kDecisionStateSize - 1) + ")");
    Require(!used[j], At("state_index", i) + " repeats entry " + std::to_string(j));
    used[j] = true;
    Require(std::isfinite(m.offset[i]), At("offset", i) + " is not finite");
    Require(std::isfinite(m.scale[i]) && m.scale[i] > 0, At("scale", i) + " must be finite and > 0");
    index_[i] = j;
    offset_[i] = m.offset[i];
    scale_[i] = m.scale[i];
  }
  Require(m.centres.allFinite(), "centres has a non-finite value");
  Require(m.weights.allFinite(), "weights has a non-finite value");
  Require(std::isfinite(m.sigma_s) && m.sigma_s > 0, "sigma_s must be finite and > 0");
  Require(m.epsilon >= 0 && m.epsilon <= 1, "epsilon must be in [0, 1]");
  centres_.resize(static_cast<std::size_t>(K_) * n_);
  w_.resize(static_cast<std::size_t>(K_) * kNumActions);
  for (int k = 0; k < K_; ++k) {
    for (int i = 0; i < n_; ++i) centres_[k * n_ + i] = m.centres(k, i);
    for (int a = 0; a < kNumActions; ++a) w_[k * kNumActions + a] = m.weights[a * K_ + k];
  }
  two_sigma2_ = 2.0 * (m.sigma_s * m.sigma_s);
  epsilon_ = m.epsilon;
  version_ = m.version;
}

void LspiPolicy::QValues(const double* x, double q[kNumActions]) const {
  std::array<double, kDecisionStateSize> u;
  for (int i = 0; i < n_; ++i) u[i] = (x[index_[i]] - offset_[i]) / scale_[i];
  for (int a = 0; a < kNumActions; ++a) q[a] = 0.0;
  const double* c = centres_.data();
  const double* w = w_.data();
  for (int k = 0; k < K_; ++k, c += n_, w += kNumActions) {
    double d2 = 0.0;
    for (int i = 0; i < n_; ++i) {
      const double d = u[i] - c[i];
      d2 += d * d;
    }
    const double psi = std::exp(-d2 / two_sigma2_);
    for (int a = 0; a < kNumActions; ++a) q[a] += w[a] * psi;
  }
}

int LspiPolicy::Greedy(const double q[kNumActions]) {
  int best = 0;
  for (int a = 1; a < kNumActions; ++a)
    if (q[a] > q[best]) best = a;
  return best;
}

Decision LspiPolicy::Decide(const DecisionInput& in) {
  if (!in.from_racket_frame || !in.has_swing) return {};
  DecisionStateVector(in, x_.data());
  double q[kNumActions];
  QValues(x_.data(), q);
  int action = Greedy(q);
  bool explore = false;
  if (epsilon_ > 0 && rng_.Uniform01() < epsilon_) {
    // One of the other three actions, uniformly.
    const int r = static_cast<int>(rng_.NextU64() % (kNumActions - 1));
    action = r < action ? r : r + 1;
    explore = true;
  }
  if (action == 0) return {false, PreparationPose::kNone, explore};
  return {true, static_cast<PreparationPose>(action - 1), explore};
}

}  // namespace ttbot::decision
