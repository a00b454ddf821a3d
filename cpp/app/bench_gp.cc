#include "app/bench_gp.h"

#include <random>
#include <vector>

#include "prediction/gp_target_predictor.h"

namespace ttbot::bench {
namespace {

constexpr int kSamples = 7800, kInducing = 100, kBlock = 48;  // blocks of 48 (<= 64), as a budget keeps them

// A model of random data at the paper's knowledge-base scale: its numbers mean nothing, its
// sizes (and so its cost) are those of a fitted one.
prediction::GpTargetModel RandomModel(std::mt19937_64* rng) {
  std::normal_distribution<double> normal(0.0, 1.0);
  std::uniform_real_distribution<double> uniform(0.0, 1.0);
  const int d = prediction::kStrokeFeatures, n_blocks = (kSamples + kBlock - 1) / kBlock;
  prediction::GpTargetModel m;
  m.version = 1;
  m.input_mean = Eigen::VectorXd::Zero(d);
  m.input_scale = Eigen::VectorXd::Ones(d);
  m.train_u.resize(kSamples, d);
  for (int i = 0; i < kSamples; ++i)
    for (int j = 0; j < d; ++j) m.train_u(i, j) = normal(*rng);
  m.train_y.resize(2, kSamples);
  for (int i = 0; i < kSamples; ++i) {
    m.train_y(0, i) = 0.3 * std::sin(m.train_u(i, 0)) + 0.02 * normal(*rng);
    m.train_y(1, i) = 0.9 + 0.2 * std::cos(m.train_u(i, 1)) + 0.02 * normal(*rng);
  }
  m.target_mean << 0.0, 0.9;
  m.length_scale.resize(2, d);
  for (int a = 0; a < 2; ++a)
    for (int j = 0; j < d; ++j) m.length_scale(a, j) = 2.0 + 3.0 * uniform(*rng);
  m.signal_var << 0.06, 0.04;
  m.noise_var << 5e-4, 4e-4;
  m.inducing_u.resize(kInducing, d);
  for (int i = 0; i < kInducing; ++i) m.inducing_u.row(i) = m.train_u.row(i * (kSamples / kInducing));
  // Consecutive samples form a block; its centre is their mean.
  m.block_of.resize(kSamples);
  m.block_center = Eigen::MatrixXd::Zero(n_blocks, d);
  Eigen::VectorXd count = Eigen::VectorXd::Zero(n_blocks);
  for (int i = 0; i < kSamples; ++i) {
    m.block_of[i] = i / kBlock;
    m.block_center.row(i / kBlock) += m.train_u.row(i);
    count[i / kBlock] += 1;
  }
  for (int b = 0; b < n_blocks; ++b) m.block_center.row(b) /= count[b];
  m.block_scale = Eigen::VectorXd::Ones(d);
  // A variance calibration of 8 phase bins, as `ttbot gp fit` makes by default.
  m.phase_bias = 0.2;
  m.phase_weights = 0.01 * Eigen::VectorXd::Ones(d);
  m.var_bin_start = Eigen::VectorXd::LinSpaced(8, 0.0, 0.35);
  m.var_scale = Eigen::MatrixXd::Constant(2, 8, 1.1);
  return m;
}

}  // namespace

Result BenchGpQuery(double seconds) {
  std::mt19937_64 rng(11);
  prediction::GpTargetPredictor p(RandomModel(&rng));
  // Queries near the training inputs: every block gets its turn.
  std::normal_distribution<double> normal(0.0, 1.0);
  std::vector<double> queries(1024 * prediction::kStrokeFeatures);
  for (double& x : queries) x = normal(rng);
  std::size_t k = 0;
  double mean[2], var[2];
  Result r = Measure("gp_query", seconds, [&] {
    p.PredictInputs(&queries[(k++ % 1024) * prediction::kStrokeFeatures], mean, var);
    DoNotOptimize(mean[0] + mean[1] + var[0] + var[1]);
  });
  r.note = "n " + std::to_string(kSamples) + ", B " + std::to_string(p.n_inducing()) + ", " +
           std::to_string(p.n_blocks()) + " blocks of <= " + std::to_string(p.max_block()) + ", 8 phase bins, goal p99 <= " +
           Num(kGpQueryP99GoalUs) + " us";
  r.extra_json = "\"p99_goal_us\": " + Num(kGpQueryP99GoalUs);
  return r;
}

}  // namespace ttbot::bench
