// GpTargetPredictor (prediction/gp_target_predictor.h) against references computed here from
// the definitions, on random data:
//   - one block holding every sample: PIC is the exact GP (Rasmussen and Williams eq. 2.23-2.24,
//     solved with LDLT) — to 1e-9;
//   - the inducing inputs = the training inputs, no jitter: Q = K, the exact GP again — to 1e-7;
//   - the general case (few inducing inputs, several blocks): the PIC predictive of Snelson and
//     Ghahramani's eq. 8 built as dense matrices, K_ff ~ Q_ff + blockdiag(K_ff - Q_ff) and
//     K_*f ~ Q_*f + [block of *](K_*f - Q_*f) — to 1e-8; and it is not the exact GP;
//   - block assignment (nearest centre, lowest index on a tie), invalid observations, refusals.
// The zero-allocation check of Predict is in tests/cpp/rt/realtime_safety_test.cc (malloc counters).
#include "prediction/gp_target_predictor.h"

#include <gtest/gtest.h>

#include <Eigen/Cholesky>
#include <Eigen/Dense>
#include <cmath>
#include <random>
#include <stdexcept>
#include <string>

#include "prediction/stroke_features.h"
#include "support/random_gp_model.h"

namespace ttbot::prediction {
namespace {

using test_support::RandomGpModel;
using test_support::RandomGpOptions;

// k(a, b) = s2 exp(-1/2 sum ((a_i - b_i) / l_i)^2), rows of P and Q.
Eigen::MatrixXd K(const Eigen::MatrixXd& P, const Eigen::MatrixXd& Q, const Eigen::VectorXd& l, double s2) {
  Eigen::MatrixXd out(P.rows(), Q.rows());
  for (int i = 0; i < P.rows(); ++i)
    for (int j = 0; j < Q.rows(); ++j)
      out(i, j) = s2 * std::exp(-0.5 * ((P.row(i) - Q.row(j)).transpose().cwiseQuotient(l)).squaredNorm());
  return out;
}

struct Reference {
  double mean, var;
};

// The exact GP of axis a at standardised input u.
Reference ExactGp(const GpTargetModel& m, int a, const Eigen::RowVectorXd& u) {
  const Eigen::VectorXd l = m.length_scale.row(a).transpose();
  const double s2 = m.signal_var[a], sn = m.noise_var[a];
  Eigen::MatrixXd Kff = K(m.train_u, m.train_u, l, s2);
  Kff.diagonal().array() += sn;
  const Eigen::LDLT<Eigen::MatrixXd> ldlt(Kff);
  const Eigen::VectorXd yc = m.train_y.row(a).transpose().array() - m.target_mean[a];
  const Eigen::VectorXd ks = K(m.train_u, u, l, s2).col(0);
  return {m.target_mean[a] + ks.dot(ldlt.solve(yc)), s2 - ks.dot(ldlt.solve(ks)) + sn};
}

// The PIC predictive as dense matrices (Snelson and Ghahramani 2007, eq. 8), the query in `block`.
Reference DensePic(const GpTargetModel& m, int a, const Eigen::RowVectorXd& u, int block) {
  const Eigen::VectorXd l = m.length_scale.row(a).transpose();
  const double s2 = m.signal_var[a], sn = m.noise_var[a];
  const int n = m.n_train();
  Eigen::MatrixXd Kuu = K(m.inducing_u, m.inducing_u, l, s2);
  Kuu.diagonal().array() += m.jitter * s2;
  const Eigen::LDLT<Eigen::MatrixXd> uu(Kuu);
  const Eigen::MatrixXd Kfu = K(m.train_u, m.inducing_u, l, s2);
  const Eigen::MatrixXd Qff = Kfu * uu.solve(Kfu.transpose());
  const Eigen::MatrixXd Kff = K(m.train_u, m.train_u, l, s2);
  Eigen::MatrixXd C = Qff;
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < n; ++j)
      if (m.block_of[i] == m.block_of[j]) C(i, j) = Kff(i, j);
  C.diagonal().array() += sn;
  const Eigen::VectorXd ku = K(m.inducing_u, u, l, s2).col(0);
  const Eigen::VectorXd kf = K(m.train_u, u, l, s2).col(0);
  Eigen::VectorXd ks = Kfu * uu.solve(ku);  // Q_f*
  for (int i = 0; i < n; ++i)
    if (m.block_of[i] == block) ks[i] = kf[i];
  const Eigen::LDLT<Eigen::MatrixXd> cc(C);
  const Eigen::VectorXd yc = m.train_y.row(a).transpose().array() - m.target_mean[a];
  return {m.target_mean[a] + ks.dot(cc.solve(yc)), s2 - ks.dot(cc.solve(ks)) + sn};
}

// Raw queries: mostly random, some next to training inputs (where the local part matters).
std::vector<Eigen::VectorXd> Queries(const GpTargetModel& m, int count, unsigned seed) {
  std::mt19937_64 rng(seed);
  std::normal_distribution<double> normal(0.0, 1.0);
  std::vector<Eigen::VectorXd> out;
  for (int q = 0; q < count; ++q) {
    Eigen::VectorXd u(m.n_inputs());
    for (int i = 0; i < u.size(); ++i) u[i] = (q % 3 == 0 ? m.train_u(q % m.n_train(), i) : 0.0) + (q % 3 == 0 ? 0.05 : 1.0) * normal(rng);
    out.push_back(m.input_mean + m.input_scale.cwiseProduct(u));
  }
  return out;
}

Eigen::RowVectorXd Standardised(const GpTargetModel& m, const Eigen::VectorXd& x) {
  return ((x - m.input_mean).cwiseQuotient(m.input_scale)).transpose();
}

TEST(GpTargetPredictor, OneBlockIsTheExactGp) {
  RandomGpOptions o;
  o.n = 80;
  o.n_inducing = 10;
  const GpTargetModel m = RandomGpModel(o);
  GpTargetPredictor p(m);
  double worst_mean = 0, worst_var = 0;
  for (const Eigen::VectorXd& x : Queries(m, 30, 7)) {
    double mean[2], var[2];
    p.PredictInputs(x.data(), mean, var);
    for (int a = 0; a < 2; ++a) {
      const Reference r = ExactGp(m, a, Standardised(m, x));
      EXPECT_NEAR(mean[a], r.mean, 1e-9);
      EXPECT_NEAR(var[a], r.var, 1e-9);
      worst_mean = std::max(worst_mean, std::abs(mean[a] - r.mean));
      worst_var = std::max(worst_var, std::abs(var[a] - r.var));
    }
  }
  std::printf("one block vs exact GP: |mean| %.2e, |var| %.2e\n", worst_mean, worst_var);
}

TEST(GpTargetPredictor, InducingInputsAtTheSamplesIsTheExactGp) {
  RandomGpOptions o;
  o.n = 60;
  o.n_blocks = 6;
  o.inducing_are_samples = true;
  o.jitter = 0.0;
  const GpTargetModel m = RandomGpModel(o);
  GpTargetPredictor p(m);
  EXPECT_EQ(p.n_blocks(), 6);
  for (const Eigen::VectorXd& x : Queries(m, 30, 8)) {
    double mean[2], var[2];
    p.PredictInputs(x.data(), mean, var);
    for (int a = 0; a < 2; ++a) {
      const Reference r = ExactGp(m, a, Standardised(m, x));
      EXPECT_NEAR(mean[a], r.mean, 1e-7);
      EXPECT_NEAR(var[a], r.var, 1e-7);
    }
  }
}

TEST(GpTargetPredictor, SparseWithBlocksIsTheDensePicPredictiveAndNotTheExactGp) {
  RandomGpOptions o;
  o.n = 90;
  o.n_inducing = 6;
  o.n_blocks = 7;
  const GpTargetModel m = RandomGpModel(o);
  GpTargetPredictor p(m);
  double off_exact = 0;
  for (const Eigen::VectorXd& x : Queries(m, 30, 9)) {
    double mean[2], var[2];
    p.PredictInputs(x.data(), mean, var);
    const Eigen::RowVectorXd u = Standardised(m, x);
    const int block = p.BlockOf(u.data());
    for (int a = 0; a < 2; ++a) {
      const Reference r = DensePic(m, a, u, block);
      EXPECT_NEAR(mean[a], r.mean, 1e-8);
      EXPECT_NEAR(var[a], r.var, 1e-8);
      off_exact = std::max(off_exact, std::abs(mean[a] - ExactGp(m, a, u).mean));
    }
  }
  EXPECT_GT(off_exact, 1e-3);  // the approximation is one: these references tell the cases apart
}

TEST(GpTargetPredictor, AQueryJoinsTheNearestBlockCentreInBlockScaleUnits) {
  RandomGpOptions o;
  o.n = 40;
  o.n_blocks = 4;
  GpTargetModel m = RandomGpModel(o);
  m.block_scale.setOnes();
  m.block_scale[0] = 100.0;  // input 0 hardly counts
  GpTargetPredictor p(m);
  std::mt19937_64 rng(3);
  std::normal_distribution<double> normal(0.0, 1.0);
  for (int q = 0; q < 50; ++q) {
    Eigen::VectorXd u(15);
    for (int i = 0; i < 15; ++i) u[i] = normal(rng);
    int best = 0;
    for (int b = 1; b < 4; ++b)
      if (((u - m.block_center.row(b).transpose()).cwiseQuotient(m.block_scale)).squaredNorm() <
          ((u - m.block_center.row(best).transpose()).cwiseQuotient(m.block_scale)).squaredNorm())
        best = b;
    EXPECT_EQ(p.BlockOf(u.data()), best);
  }
  // A tie goes to the lowest index.
  m.block_center.row(3) = m.block_center.row(1);
  GpTargetPredictor tie(m);
  const Eigen::VectorXd at = m.block_center.row(1).transpose();
  EXPECT_EQ(tie.BlockOf(at.data()), 1);
}

TEST(GpTargetPredictor, PredictsFromTheStrokeFeaturesAndNeedsARacketAndABall) {
  RandomGpOptions o;
  o.n = 50;
  o.n_blocks = 3;
  const GpTargetModel m = RandomGpModel(o);
  GpTargetPredictor p(m);
  EXPECT_EQ(p.version(), 42);
  EXPECT_TRUE(p.has_model());
  TargetObservation obs;
  obs.has_racket = obs.has_ball = true;
  obs.racket_center = {1.2, 0.1, 1.0};
  obs.racket_velocity = {-3.0, 0.5, 1.0};
  obs.racket_normal = {-0.9, 0.1, 0.4};
  obs.ball_pos = {1.3, 0.2, 1.0};
  obs.ball_vel = {4.0, -0.2, 0.3};
  TargetPrediction out;
  ASSERT_TRUE(p.Predict(obs, &out));
  double x[15];
  ASSERT_TRUE(StrokeFeatures(obs, x));
  EXPECT_EQ(x[3], -3.0);   // racket velocity follows the centre
  EXPECT_EQ(x[6], -0.9);   // then the normal
  EXPECT_EQ(x[14], 0.3);   // ball velocity last
  double mean[2], var[2];
  p.PredictInputs(x, mean, var);
  EXPECT_TRUE(out.valid);
  EXPECT_EQ(out.mean_x, mean[0]);
  EXPECT_EQ(out.mean_z, mean[1]);
  EXPECT_EQ(out.var_x, var[0]);
  EXPECT_EQ(out.var_z, var[1]);
  EXPECT_EQ(out.model_version, 42);
  for (bool racket : {false, true}) {
    TargetObservation partial = obs;
    partial.has_racket = racket;
    partial.has_ball = !racket;
    EXPECT_FALSE(p.Predict(partial, &out));
    EXPECT_FALSE(out.valid);
  }
}

TEST(GpTargetPredictor, TheCalibrationScalesEachVarianceByItsPhaseBinAndLeavesTheMeans) {
  RandomGpOptions o;
  o.n = 40;
  o.n_blocks = 3;
  o.var_bins = 4;  // starts 0.0, 0.1, 0.2, 0.3; p = 0.2 + 0.05 u_0 - 0.03 u_4
  const GpTargetModel cal = RandomGpModel(o);
  GpTargetModel plain = cal;
  plain.var_bin_start.resize(0);
  GpTargetPredictor pc(cal), pp(plain);
  std::mt19937_64 rng(9);
  std::normal_distribution<double> normal(0.0, 1.0);
  int seen[4] = {0, 0, 0, 0};
  for (int q = 0; q < 400; ++q) {
    double x[15];
    for (int i = 0; i < 15; ++i) x[i] = cal.input_mean[i] + cal.input_scale[i] * 2.5 * normal(rng);
    const double u0 = (x[0] - cal.input_mean[0]) / cal.input_scale[0], u4 = (x[4] - cal.input_mean[4]) / cal.input_scale[4];
    const double p = 0.2 + 0.05 * u0 - 0.03 * u4;
    int bin = 0;  // the last start <= p; below the first start: bin 0
    for (int k = 1; k < 4; ++k)
      if (cal.var_bin_start[k] <= p) bin = k;
    ++seen[bin];
    double mc[2], vc[2], mp[2], vp[2];
    pc.PredictInputs(x, mc, vc);
    pp.PredictInputs(x, mp, vp);
    for (int a = 0; a < 2; ++a) {
      EXPECT_EQ(mc[a], mp[a]);
      EXPECT_NEAR(vc[a], vp[a] * cal.var_scale(a, bin), 1e-15 * vc[a]);
    }
  }
  for (int k = 0; k < 4; ++k) EXPECT_GT(seen[k], 10) << "bin " << k << " was not exercised";
  // An input that is not finite (other than the swing time) is no observation: NaN, as Python.
  double x[15], mean[2], var[2];
  for (int i = 0; i < 15; ++i) x[i] = cal.input_mean[i];
  x[7] = std::nan("");
  pc.PredictInputs(x, mean, var);
  for (int a = 0; a < 2; ++a) EXPECT_TRUE(std::isnan(mean[a]) && std::isnan(var[a]));
}

TEST(GpTargetPredictor, RefusesInconsistentModelsNamingWhatIsWrong) {
  RandomGpOptions o;
  o.n = 30;
  o.n_blocks = 3;
  const GpTargetModel good = RandomGpModel(o);
  auto message = [](const GpTargetModel& m) {
    try {
      GpTargetPredictor p(m);
    } catch (const std::invalid_argument& e) {
      return std::string(e.what());
    }
    return std::string("accepted");
  };
  EXPECT_EQ(message(good), "accepted");
  GpTargetModel m = good;
  m.noise_var[1] = -1.0;  // Lambda_b not positive definite
  EXPECT_NE(message(m).find("axis Z: Lambda of block 0 is not positive definite"), std::string::npos) << message(m);
  m = good;
  m.block_of[5] = 3;
  EXPECT_NE(message(m).find("block_of[5] = 3 is not a block"), std::string::npos) << message(m);
  m = good;
  m.block_of.setZero();
  EXPECT_NE(message(m).find("block 1 is empty"), std::string::npos) << message(m);
  o.var_bins = 3;
  const GpTargetModel calibrated = RandomGpModel(o);
  m = calibrated;
  m.var_scale(1, 2) = 0.0;
  EXPECT_NE(message(m).find("var_scale must be finite and > 0"), std::string::npos) << message(m);
  m = calibrated;
  m.var_bin_start[1] = m.var_bin_start[0];
  EXPECT_NE(message(m).find("var_bin_start must increase strictly"), std::string::npos) << message(m);
  m = calibrated;
  m.phase_weights.conservativeResize(14);
  EXPECT_NE(message(m).find("phase_weights is 14 x 1"), std::string::npos) << message(m);
  m = good;
  m.length_scale.conservativeResize(2, 14);
  EXPECT_NE(message(m).find("length_scale is 2 x 14"), std::string::npos) << message(m);
}

}  // namespace
}  // namespace ttbot::prediction
