#pragma once
// GP target models of random data for tests: n samples of 15 standardised inputs ~ N(0, 1), each
// axis's target a smooth function of them plus noise, hyperparameters drawn in plausible ranges.
// Blocks: every sample joins the nearest of n_blocks distinct samples (so none is empty), and a
// block's centre is the mean of its members, as sparse_gp.partition leaves them.

#include <random>

#include "prediction/gp_target_predictor.h"

namespace ttbot::test_support {

struct RandomGpOptions {
  int n = 60;
  int n_inducing = 8;
  int n_blocks = 1;
  bool inducing_are_samples = false;  ///< Z = the training inputs (then n_inducing = n)
  double jitter = 1e-8;
  int var_bins = 0;  ///< > 0: a variance calibration of this many phase bins
  unsigned seed = 1;
};

inline prediction::GpTargetModel RandomGpModel(const RandomGpOptions& o) {
  std::mt19937_64 rng(o.seed);
  std::normal_distribution<double> normal(0.0, 1.0);
  std::uniform_real_distribution<double> uniform(0.0, 1.0);
  const int d = prediction::kStrokeFeatures;
  prediction::GpTargetModel m;
  m.version = 42;
  m.n_strokes = o.n / 4;
  m.input_mean.resize(d);
  m.input_scale.resize(d);
  for (int i = 0; i < d; ++i) {
    m.input_mean[i] = normal(rng);
    m.input_scale[i] = 0.2 + uniform(rng);
  }
  m.train_u.resize(o.n, d);
  for (int i = 0; i < o.n; ++i)
    for (int j = 0; j < d; ++j) m.train_u(i, j) = normal(rng);
  m.target_mean << 0.1 * normal(rng), 0.9 + 0.1 * normal(rng);
  m.train_y.resize(2, o.n);
  for (int i = 0; i < o.n; ++i) {
    const auto u = m.train_u.row(i);
    m.train_y(0, i) = m.target_mean[0] + 0.3 * std::sin(u[0] + 0.5 * u[3]) + 0.1 * u[5] + 0.02 * normal(rng);
    m.train_y(1, i) = m.target_mean[1] + 0.2 * std::cos(u[1]) - 0.1 * u[9] * u[2] + 0.02 * normal(rng);
  }
  m.length_scale.resize(2, d);
  for (int a = 0; a < 2; ++a)
    for (int j = 0; j < d; ++j) m.length_scale(a, j) = 2.0 + 3.0 * uniform(rng);
  m.signal_var << 0.05 + 0.05 * uniform(rng), 0.03 + 0.05 * uniform(rng);
  m.noise_var << 4e-4 + 4e-4 * uniform(rng), 3e-4 + 4e-4 * uniform(rng);
  m.jitter = o.jitter;
  if (o.inducing_are_samples) {
    m.inducing_u = m.train_u;
  } else {
    m.inducing_u.resize(o.n_inducing, d);
    for (int i = 0; i < o.n_inducing; ++i)
      for (int j = 0; j < d; ++j) m.inducing_u(i, j) = normal(rng);
  }
  // Blocks around n_blocks distinct samples (the first of each stride), in plain distances.
  m.block_scale = Eigen::VectorXd::Ones(d);
  Eigen::MatrixXd seeds(o.n_blocks, d);
  for (int b = 0; b < o.n_blocks; ++b) seeds.row(b) = m.train_u.row(b * (o.n / o.n_blocks));
  m.block_of.resize(o.n);
  for (int i = 0; i < o.n; ++i) {
    int best = 0;
    for (int b = 1; b < o.n_blocks; ++b)
      if ((m.train_u.row(i) - seeds.row(b)).squaredNorm() < (m.train_u.row(i) - seeds.row(best)).squaredNorm()) best = b;
    m.block_of[i] = best;
  }
  m.block_center = Eigen::MatrixXd::Zero(o.n_blocks, d);
  Eigen::VectorXd count = Eigen::VectorXd::Zero(o.n_blocks);
  for (int i = 0; i < o.n; ++i) {
    m.block_center.row(m.block_of[i]) += m.train_u.row(i);
    count[m.block_of[i]] += 1;
  }
  for (int b = 0; b < o.n_blocks; ++b) m.block_center.row(b) /= count[b];
  if (o.var_bins > 0) {  // phase p = 0.2 + 0.05 u_0 - 0.03 u_4, bins 0.1 s apart around it
    m.phase_bias = 0.2;
    m.phase_weights = Eigen::VectorXd::Zero(d);
    m.phase_weights[0] = 0.05;
    m.phase_weights[4] = -0.03;
    m.var_bin_start.resize(o.var_bins);
    m.var_scale.resize(2, o.var_bins);
    for (int k = 0; k < o.var_bins; ++k) {
      m.var_bin_start[k] = 0.2 + 0.1 * (k - o.var_bins / 2);
      m.var_scale(0, k) = 0.5 + 0.4 * k;
      m.var_scale(1, k) = 1.5 - 0.1 * k;
    }
  }
  return m;
}

}  // namespace ttbot::test_support
