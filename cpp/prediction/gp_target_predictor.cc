#include "prediction/gp_target_predictor.h"

#include <Eigen/Cholesky>

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>

#include "prediction/gp_query_kernels.h"

namespace ttbot::prediction {
namespace {

[[noreturn]] void Fail(const std::string& what) { throw std::invalid_argument("GpTargetPredictor: " + what); }

const char* AxisName(int a) { return a == 0 ? "X" : "Z"; }

// k between the rows of P (np, d) and Q (nq, d), both already divided by the length scales.
Eigen::MatrixXd Kernel(const Eigen::MatrixXd& P, const Eigen::MatrixXd& Q, double s2) {
  Eigen::MatrixXd K(P.rows(), Q.rows());
  for (Eigen::Index j = 0; j < Q.rows(); ++j)
    for (Eigen::Index i = 0; i < P.rows(); ++i) K(i, j) = s2 * std::exp(-0.5 * (P.row(i) - Q.row(j)).squaredNorm());
  return K;
}

// As sparse_gp._inv_spd: the inverse by a Cholesky solve of the identity, symmetrised.
Eigen::MatrixXd InvSpd(const Eigen::MatrixXd& K, const std::string& what) {
  const Eigen::LLT<Eigen::MatrixXd> llt(K);
  if (llt.info() != Eigen::Success) Fail(what + " is not positive definite (its Cholesky factorisation failed)");
  const Eigen::MatrixXd inv = llt.solve(Eigen::MatrixXd::Identity(K.rows(), K.cols()));
  return 0.5 * (inv + inv.transpose());
}

// The rows of X (one input each) divided by the length scales l.
Eigen::MatrixXd Scaled(const Eigen::MatrixXd& rows, const Eigen::VectorXd& l) {
  Eigen::MatrixXd out = rows;
  for (Eigen::Index i = 0; i < out.cols(); ++i) out.col(i) /= l[i];
  return out;
}

void CheckShape(const char* name, Eigen::Index rows, Eigen::Index cols, Eigen::Index want_rows, Eigen::Index want_cols) {
  if (rows != want_rows || cols != want_cols)
    Fail(std::string(name) + " is " + std::to_string(rows) + " x " + std::to_string(cols) + ", expected " +
         std::to_string(want_rows) + " x " + std::to_string(want_cols));
}

}  // namespace

GpTargetPredictor::GpTargetPredictor(const GpTargetModel& m) : version_(m.version), feature_set_(m.feature_set) {
  d_ = m.n_inputs();
  n_inducing_ = m.n_inducing();
  const int n = m.n_train(), nb = m.n_blocks();
  if (FeatureSetInputs(feature_set_) == 0) Fail("feature_set " + std::to_string(feature_set_) + " is not known");
  if (d_ != FeatureSetInputs(feature_set_))
    Fail("n_inputs " + std::to_string(d_) + ": feature set " + std::to_string(feature_set_) + " has " +
         std::to_string(FeatureSetInputs(feature_set_)) + " inputs");
  if (n < 1 || n_inducing_ < 1 || nb < 1) Fail("needs at least one training sample, inducing input and block");
  CheckShape("input_scale", m.input_scale.size(), 1, d_, 1);
  CheckShape("train_u", m.train_u.rows(), m.train_u.cols(), n, d_);
  CheckShape("block_of", m.block_of.size(), 1, n, 1);
  CheckShape("block_scale", m.block_scale.size(), 1, d_, 1);
  CheckShape("block_center", m.block_center.rows(), m.block_center.cols(), nb, d_);
  CheckShape("inducing_u", m.inducing_u.rows(), m.inducing_u.cols(), n_inducing_, d_);
  CheckShape("train_y", m.train_y.rows(), m.train_y.cols(), 2, n);
  CheckShape("length_scale", m.length_scale.rows(), m.length_scale.cols(), 2, d_);
  if (!(m.jitter >= 0)) Fail("jitter must be >= 0");
  const int k = m.n_var_bins();
  if (k > 0) {
    CheckShape("phase_weights", m.phase_weights.size(), 1, d_, 1);
    CheckShape("var_scale", m.var_scale.rows(), m.var_scale.cols(), 2, k);
    if (!std::isfinite(m.phase_bias) || !m.phase_weights.allFinite() || !m.var_bin_start.allFinite())
      Fail("the calibration's phase_bias, phase_weights and var_bin_start must be finite");
    for (int i = 1; i < k; ++i)
      if (!(m.var_bin_start[i] > m.var_bin_start[i - 1])) Fail("var_bin_start must increase strictly");
    if (!m.var_scale.allFinite() || !(m.var_scale.array() > 0).all()) Fail("var_scale must be finite and > 0");
    phase_bias_ = m.phase_bias;
    phase_weights_ = m.phase_weights;
    var_bin_start_ = m.var_bin_start;
    var_scale_ = m.var_scale;
  }
  // Blocks' members in increasing sample order (sparse_gp.Partition.members).
  std::vector<std::vector<int>> members(nb);
  for (int i = 0; i < n; ++i) {
    const int b = m.block_of[i];
    if (b < 0 || b >= nb) Fail("block_of[" + std::to_string(i) + "] = " + std::to_string(b) + " is not a block");
    members[b].push_back(i);
  }
  block_size_.resize(nb);
  for (int b = 0; b < nb; ++b) {
    if (members[b].empty()) Fail("block " + std::to_string(b) + " is empty");
    block_size_[b] = static_cast<int>(members[b].size());
    max_block_ = std::max(max_block_, block_size_[b]);
  }
  input_mean_ = m.input_mean;
  input_scale_ = m.input_scale;
  inv_block_scale_ = m.block_scale.cwiseInverse();
  block_center_ = m.block_center;
  block_d2_.resize(nb);
  inducing_u_ = m.inducing_u;
  block_u_.resize(nb);
  for (int a = 0; a < 2; ++a) Fit(m, a, members);
  u_.resize(d_);
  for (Eigen::VectorXd* v : {&ku_, &wu_, &r_, &work_}) v->resize(n_inducing_);
  for (Eigen::VectorXd* v : {&kb_, &c_, &g_}) v->resize(max_block_);
}

void GpTargetPredictor::Fit(const GpTargetModel& m, int a, const std::vector<std::vector<int>>& members) {
  const std::string axis = std::string("axis ") + AxisName(a) + ": ";
  Axis& ax = axes_[a];
  ax.y_mean = m.target_mean[a];
  ax.s2 = m.signal_var[a];
  ax.noise = m.noise_var[a];
  const Eigen::VectorXd length_scale = m.length_scale.row(a).transpose();
  ax.inv_length_scale = length_scale.cwiseInverse();
  const Eigen::MatrixXd z = Scaled(m.inducing_u, length_scale);
  const int B = n_inducing_;
  Eigen::MatrixXd kuu = Kernel(z, z, ax.s2);
  kuu.diagonal().array() += m.jitter * ax.s2;
  // Whitened by L = chol(K_uu) (V_b = L^-1 K_ub): A = L (I + sum V_b Lambda_b^-1 V_b^T) L^T, and
  // the bracket is as well conditioned as the noise allows, where A itself is not (~1e10).
  const Eigen::LLT<Eigen::MatrixXd> llt(kuu);
  if (llt.info() != Eigen::Success) Fail(axis + "K_uu is not positive definite");
  const Eigen::MatrixXd linv = llt.matrixL().solve(Eigen::MatrixXd::Identity(B, B));
  ax.linv_t = linv.transpose();  // the query reads it by columns (gp_query_kernels.h)
  Eigen::MatrixXd A = Eigen::MatrixXd::Identity(B, B);
  Eigen::VectorXd t = Eigen::VectorXd::Zero(B);
  ax.blocks.resize(members.size());
  std::vector<Eigen::VectorXd> yc(members.size());
  for (std::size_t b = 0; b < members.size(); ++b) {
    Block& blk = ax.blocks[b];
    const auto& idx = members[b];
    const int nb = static_cast<int>(idx.size());
    Eigen::MatrixXd rows(nb, d_);
    yc[b].resize(nb);
    for (int i = 0; i < nb; ++i) {
      rows.row(i) = m.train_u.row(idx[i]);
      yc[b][i] = m.train_y(a, idx[i]) - ax.y_mean;
    }
    if (a == 0) block_u_[b] = rows;
    const Eigen::MatrixXd u = Scaled(rows, length_scale);
    blk.vt = Kernel(u, z, ax.s2) * ax.linv_t;  // V_b^T = K_bu L^-T
    Eigen::MatrixXd lam = Kernel(u, u, ax.s2) - blk.vt * blk.vt.transpose();  // K_bb - Q_bb
    lam.diagonal().array() += ax.noise;
    blk.lam_inv = InvSpd(0.5 * (lam + lam.transpose()), axis + "Lambda of block " + std::to_string(b));
    A += blk.vt.transpose() * blk.lam_inv * blk.vt;
    t += blk.vt.transpose() * (blk.lam_inv * yc[b]);
  }
  ax.a_inv = InvSpd(0.5 * (A + A.transpose()), axis + "I + sum V_b Lambda_b^-1 V_b^T");
  ax.beta = ax.a_inv * t;
  if (!ax.beta.allFinite()) Fail(axis + "beta is not finite");
  for (std::size_t b = 0; b < members.size(); ++b) {
    Block& blk = ax.blocks[b];
    blk.w = blk.lam_inv * (yc[b] - blk.vt * ax.beta);
    if (!blk.w.allFinite()) Fail(axis + "w of block " + std::to_string(b) + " is not finite");
  }
}

int GpTargetPredictor::BlockOf(const double* u) {
  // One input at a time over all centres (vectorised); lowest index on a tie (minCoeff keeps the first).
  const int nb = static_cast<int>(block_center_.rows());
  gp_kernels::WeightedSquaredDistances(block_center_.data(), nb, nb, d_, u, inv_block_scale_.data(), block_d2_.data());
  Eigen::Index best = 0;
  block_d2_.minCoeff(&best);
  return static_cast<int>(best);
}

void GpTargetPredictor::PredictAxis(const Axis& ax, int b, double* mean, double* var) {
  namespace k = gp_kernels;
  const Block& blk = ax.blocks[b];
  const int nb = block_size_[b], B = n_inducing_;
  double *ku = ku_.data(), *a = wu_.data(), *kb = kb_.data(), *c = c_.data(), *g = g_.data(), *r = r_.data();
  k::SquaredExponential(inducing_u_.data(), B, B, d_, u_.data(), ax.inv_length_scale.data(), ax.s2, ku);
  k::UpperTransposeTimes(ax.linv_t.data(), B, B, ku, a);  // a = L^-1 k_u
  k::SquaredExponential(block_u_[b].data(), nb, nb, d_, u_.data(), ax.inv_length_scale.data(), ax.s2, kb);
  for (int i = 0; i < nb; ++i) c[i] = kb[i];
  k::SubtractTimes(blk.vt.data(), nb, nb, B, a, c);  // c = k_b - V_b^T a = k_b - K_bu K_uu^-1 k_u
  *mean = ax.y_mean + k::Dot(a, ax.beta.data(), B) + k::Dot(c, blk.w.data(), nb);
  k::SymmetricTimes(blk.lam_inv.data(), nb, nb, c, g);  // g = Lambda_b^-1 c
  for (int i = 0; i < B; ++i) r[i] = a[i];
  k::SubtractTransposeTimes(blk.vt.data(), nb, nb, B, g, r);  // r = a - V_b g = L^-1 (k_u - K_ub g)
  const double q_a = k::SymmetricQuadratic(ax.a_inv.data(), B, B, r, work_.data());
  *var = std::max(0.0, ax.s2 - k::Dot(a, a, B) - k::Dot(c, g, nb) + q_a + ax.noise);
}

void GpTargetPredictor::PredictInputs(const double* x, double mean[2], double var[2]) {
  if (feature_set_ == kFeaturesStrokeSwing && std::isnan(x[kStrokeFeatures])) {
    for (int a = 0; a < 2; ++a) {  // no swing seen yet: nothing to compare with but the prior
      mean[a] = axes_[a].y_mean;
      var[a] = axes_[a].s2 + axes_[a].noise;
    }
    return;
  }
  for (int i = 0; i < d_; ++i) u_[i] = (x[i] - input_mean_[i]) / input_scale_[i];
  if (!u_.allFinite()) {  // no observation (the kernels' exp gives 0, not NaN, for a NaN argument)
    mean[0] = mean[1] = var[0] = var[1] = std::numeric_limits<double>::quiet_NaN();
    return;
  }
  const int b = BlockOf(u_.data());
  // The block's data (~48 kB per axis, a different block from query to query) is asked of memory
  // now, all at once, rather than line by line as the products reach it: a fifth off the query's
  // p99 (ttbot-bench gp_query). Of Lambda_b^-1 only the upper triangle is read.
  const auto prefetch = [](const double* p, long n) {
    const char* c = reinterpret_cast<const char*>(p);
    const long bytes = n * static_cast<long>(sizeof(double));
    for (long o = 0; o < bytes; o += 64) __builtin_prefetch(c + o, 0, 2);  // to L2
    __builtin_prefetch(c + bytes - 1, 0, 2);  // the last line, when p is not on a line's start
  };
  prefetch(block_u_[b].data(), block_u_[b].size());
  for (const Axis& ax : axes_) {
    const Block& blk = ax.blocks[b];
    prefetch(blk.vt.data(), blk.vt.size());
    const long nb = blk.lam_inv.rows();
    for (long j = 0; j < nb; ++j) prefetch(blk.lam_inv.data() + j * nb, j + 1);
  }
  for (int a = 0; a < 2; ++a) PredictAxis(axes_[a], b, &mean[a], &var[a]);
  if (var_bin_start_.size() > 0) {  // the calibration: the phase's bin scales both variances
    const double p = phase_bias_ + gp_kernels::Dot(u_.data(), phase_weights_.data(), d_);
    const double* s = var_bin_start_.data();
    const int bin = std::max(0, static_cast<int>(std::upper_bound(s, s + var_bin_start_.size(), p) - s) - 1);
    for (int a = 0; a < 2; ++a) var[a] *= var_scale_(a, bin);
  }
}

bool GpTargetPredictor::Predict(const TargetObservation& obs, TargetPrediction* out) {
  *out = TargetPrediction{};
  out->model_version = version_;
  double x[kMaxTargetInputs];
  if (TargetInputs(obs, feature_set_, x) == 0) return false;
  double mean[2], var[2];
  PredictInputs(x, mean, var);
  out->valid = true;
  out->mean_x = mean[0];
  out->mean_z = mean[1];
  out->var_x = var[0];
  out->var_z = var[1];
  return true;
}

}  // namespace ttbot::prediction
