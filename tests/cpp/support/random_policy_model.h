#pragma once
// Reaction policy models of random numbers for tests (decision/lspi_policy.h): the state is the
// default entries of python/ttbot/anticipation/policy_model.py (DEFAULT_STATE_INDEX), offsets and
// scales in plausible ranges, centres ~ N(0, 1), weights ~ N(0, 1). And decision states around
// them, so that every RBF matters.

#include <random>
#include <vector>

#include "decision/lspi_policy.h"

namespace ttbot::test_support {

inline const std::vector<int>& DefaultPolicyStateIndex() {
  static const std::vector<int> k = {0, 2, 3, 4, 5, 6, 25};
  return k;
}

inline decision::LspiPolicyModel RandomPolicyModel(int n_centres, double epsilon = 0.0, unsigned seed = 1,
                                                   double sigma_s = 1.3) {
  std::mt19937_64 rng(seed);
  std::normal_distribution<double> normal(0.0, 1.0);
  std::uniform_real_distribution<double> uniform(0.1, 2.0);
  decision::LspiPolicyModel m;
  m.version = 42;
  m.state_index = DefaultPolicyStateIndex();
  const int n = m.n_state();
  m.offset.resize(n);
  m.scale.resize(n);
  for (int i = 0; i < n; ++i) {
    m.offset[i] = 0.5 * normal(rng);
    m.scale[i] = uniform(rng);
  }
  m.centres.resize(n_centres, n);
  for (int k = 0; k < n_centres; ++k)
    for (int i = 0; i < n; ++i) m.centres(k, i) = normal(rng);
  m.sigma_s = sigma_s;
  m.weights.resize(decision::kNumActions * n_centres + 2);
  for (int j = 0; j < m.weights.size(); ++j) m.weights[j] = normal(rng);
  m.weights[decision::kNumActions * n_centres] = -1.0;
  m.weights[decision::kNumActions * n_centres + 1] = 1.0;
  m.epsilon = epsilon;
  m.n_samples = 1000;
  return m;
}

/// A hand-made policy over the time since the swing (decision-state entry 0): it waits while that
/// is below ~0.25 s, then moves to the forehand (tests/python/test_policy_core.py builds one alike), so
/// that every decision window has a run of waits before its move.
inline decision::LspiPolicyModel TimedPolicyModel() {
  const int K = 15;
  decision::LspiPolicyModel m;
  m.version = 42;
  m.state_index = {0};
  m.offset = Eigen::VectorXd::Zero(1);
  m.scale = Eigen::VectorXd::Ones(1);
  m.centres = Eigen::VectorXd::LinSpaced(K, 0.0, 0.7);
  m.sigma_s = 0.05;
  m.weights = Eigen::VectorXd::Zero(decision::kNumActions * K + 2);
  for (int k = 0; k < K; ++k) {
    m.weights[k] = m.centres(k, 0) < 0.25 ? 1.0 : 0.0;  // wait
    m.weights[K + k] = 0.5;                             // forehand
  }
  m.weights[decision::kNumActions * K] = -1.0;
  m.weights[decision::kNumActions * K + 1] = 1.0;
  return m;
}

/// A decision state (kDecisionStateSize entries) whose model state is near the model's centres.
inline std::vector<double> RandomDecisionState(const decision::LspiPolicyModel& m, std::mt19937_64* rng) {
  std::normal_distribution<double> normal(0.0, 1.0);
  std::vector<double> x(decision::kDecisionStateSize);
  for (double& v : x) v = normal(*rng);
  const int k = static_cast<int>((*rng)() % static_cast<uint64_t>(m.n_centres()));
  for (int i = 0; i < m.n_state(); ++i)
    x[m.state_index[i]] = m.offset[i] + m.scale[i] * (m.centres(k, i) + 0.5 * normal(*rng));
  return x;
}

}  // namespace ttbot::test_support
