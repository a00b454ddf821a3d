#pragma once
// The anticipation paper's target predictor (ALGORITHMS.md part A, "Target prediction"): where
// the opponent's stroke sends the ball on the robot's virtual hitting plane, X (world y) and Z
// (world z), each by its own Gaussian process, from the stroke's features at one racket frame
// (prediction/stroke_features.h).
//
// Each axis is a partially independent conditional (PIC) sparse GP (Snelson and Ghahramani 2007)
// with an ARD squared-exponential kernel; both share the standardisation, the B inducing inputs
// and the blocks of the training set. python/ttbot/anticipation/sparse_gp.py (PicAxis.fit,
// PicAxis.predict) is the reference this reproduces, step by step:
//
//   construction (allocating, off the loop), per axis, with k(a, b) = s2 exp(-|a/l - b/l|^2 / 2)
//   by explicit differences (the query: ((a - b) / l) as (a - b) times 1/l), whitened by L = chol(K_uu):
//     K_uu = k(Z, Z) + jitter s2 I = L L^T;  per block b:  V_b^T = k(U_b, Z) L^-T,
//     Lambda_b = K_bb - V_b^T V_b + sigma2 I;  M = I + sum_b V_b Lambda_b^-1 V_b^T,
//     beta = M^-1 sum_b V_b Lambda_b^-1 y_b;  w_b = Lambda_b^-1 (y_b - V_b^T beta)
//     (every inverse an SPD one: Cholesky solve of I, symmetrised; Lambda_b and M symmetrised first)
//   query u, standardised, in block b (nearest centre: sum ((u - c_b) / block_scale)^2, lowest b
//   on a tie), k_u = k(Z, u), k_b = k(U_b, u), a = L^-1 k_u:
//     c = k_b - V_b^T a,  g = Lambda_b^-1 c,  r = a - V_b g
//     mean = y_mean + a^T beta + c^T w_b
//     var  = max(0, s2 - a^T a - c^T g + r^T M^-1 r + sigma2)   (the target's variance)
//   then, with a calibration, var *= var_scale(axis, bin of the phase) (GpTargetModel)
// M is A = K_uu + sum K_ub Lambda_b^-1 K_bu of sparse_gp.py whitened (A = L M L^T): A's condition
// number reaches ~1e10 at this problem's noise, M's stays near n s2 / sigma2, so the two
// implementations agree to 1e-9 where explicit inverses of A would not.
//
// A query costs O(B^2 + B n_b + n_b^2) per axis and allocates nothing: every buffer is sized at
// construction for B and the largest block. The products are prediction/gp_query_kernels.h's,
// built for the CPU the query runs on (AVX-512 or AVX2 with FMA where there is one): the kernel
// vectors one input at a time over all points, L^-1 k_u reading only the upper triangle of L^-T
// (stored so) and r^T M^-1 r only M^-1's upper one. Its sums are reassociated (vector lanes), so the order of
// operations is Python's up to that: the two agree to 1e-9, not bit for bit.

#include <array>
#include <cstdint>
#include <vector>

#include <Eigen/Core>

#include "prediction/stroke_features.h"
#include "prediction/target_predictor.h"

namespace ttbot::prediction {

/// The fitted model, as gp_target_model_t carries it (axis 0 = X, axis 1 = Z). All inputs but
/// input_mean/input_scale are standardised: u = (x - input_mean) / input_scale.
struct GpTargetModel {
  int64_t version = 0;
  int feature_set = kFeaturesStroke;  ///< kFeatures* of stroke_features.h: what the inputs are
  int n_strokes = 0;                ///< knowledge-base strokes the samples come from (information)
  Eigen::VectorXd input_mean;       ///< (d)
  Eigen::VectorXd input_scale;      ///< (d) > 0
  Eigen::MatrixXd train_u;          ///< (n, d): one training input per row
  Eigen::VectorXi block_of;         ///< (n): each sample's block, 0..n_blocks-1, none empty
  Eigen::VectorXd block_scale;      ///< (d) > 0: the metric of block assignment
  Eigen::MatrixXd block_center;     ///< (n_blocks, d)
  Eigen::MatrixXd inducing_u;       ///< (B, d)
  Eigen::Vector2d target_mean = Eigen::Vector2d::Zero();  ///< y = target_mean[a] + GP_a [m]
  Eigen::MatrixXd train_y;          ///< (2, n) training targets [m]
  Eigen::MatrixXd length_scale;     ///< (2, d) > 0, standardised units
  Eigen::Vector2d signal_var = Eigen::Vector2d::Ones();  ///< s2 [m^2] > 0
  Eigen::Vector2d noise_var = Eigen::Vector2d::Ones();   ///< sigma2 [m^2] > 0
  double jitter = 1e-8;             ///< K_uu += jitter s2 I, >= 0
  // The variance calibration (python/ttbot/anticipation/calibration.py; none when var_bin_start is
  // empty): the phase p = phase_bias + u . phase_weights [s]; its bin k the last with
  // var_bin_start[k] <= p (0 below the first); each axis's variance times var_scale(a, k).
  double phase_bias = 0;
  Eigen::VectorXd phase_weights;    ///< (d), or empty without a calibration
  Eigen::VectorXd var_bin_start;    ///< (k) strictly increasing
  Eigen::MatrixXd var_scale;        ///< (2, k) > 0

  int n_inputs() const { return static_cast<int>(input_mean.size()); }
  int n_train() const { return static_cast<int>(train_u.rows()); }
  int n_inducing() const { return static_cast<int>(inducing_u.rows()); }
  int n_blocks() const { return static_cast<int>(block_center.rows()); }
  int n_var_bins() const { return static_cast<int>(var_bin_start.size()); }
};

class GpTargetPredictor final : public TargetPredictor {
 public:
  /// Precomputes both axes (allocates; milliseconds to seconds). Throws std::invalid_argument
  /// naming the field or matrix when the model is inconsistent (sizes, n_inputs other than its
  /// feature set's, block_of out of range, an empty block) or a Cholesky factorisation fails.
  explicit GpTargetPredictor(const GpTargetModel& model);

  /// From the observation's inputs (stroke_features.h); invalid without a racket or a ball; the
  /// prior (target_mean, s2 + sigma2) before a swing is seen with FEATURES_STROKE_SWING.
  /// Allocation-free.
  bool Predict(const TargetObservation& obs, TargetPrediction* out) override;
  int64_t version() const override { return version_; }
  bool has_model() const override { return true; }
  int Inputs(const TargetObservation& obs, double* out) const override {
    return TargetInputs(obs, feature_set_, out);
  }

  /// Mean and variance of X (index 0) and Z (1) at raw (unstandardised) inputs x[0..d-1], the
  /// variances calibrated when the model has a calibration; with FEATURES_STROKE_SWING and x[15]
  /// NaN (no swing seen), the prior (not calibrated); any other input not finite: NaN means and
  /// variances (no observation). Allocation-free.
  void PredictInputs(const double* x, double mean[2], double var[2]);
  /// The block a standardised input u[0..d-1] joins (nearest centre, lowest index on a tie).
  /// Allocation-free.
  int BlockOf(const double* u);

  int n_inputs() const { return d_; }
  int feature_set() const { return feature_set_; }
  int n_inducing() const { return n_inducing_; }
  int n_blocks() const { return static_cast<int>(block_size_.size()); }
  int max_block() const { return max_block_; }

 private:
  struct Block {
    Eigen::MatrixXd vt;       // (n_b, B): V_b^T = K_bu L^-T
    Eigen::MatrixXd lam_inv;  // (n_b, n_b): Lambda_b^-1, symmetric; the query reads its upper triangle
    Eigen::VectorXd w;        // (n_b)
  };
  struct Axis {
    double y_mean = 0, s2 = 1, noise = 1;
    Eigen::VectorXd inv_length_scale;  // (d)
    Eigen::MatrixXd linv_t;        // (B, B): L^-T, L = chol(K_uu): upper triangular
    Eigen::MatrixXd a_inv;         // (B, B): (I + sum V_b Lambda_b^-1 V_b^T)^-1
    Eigen::VectorXd beta;          // (B): a_inv sum V_b Lambda_b^-1 y_b
    std::vector<Block> blocks;
  };
  void Fit(const GpTargetModel& m, int axis, const std::vector<std::vector<int>>& members);
  void PredictAxis(const Axis& ax, int block, double* mean, double* var);

  int64_t version_ = 0;
  int feature_set_ = kFeaturesStroke;
  int d_ = 0, n_inducing_ = 0, max_block_ = 0;
  Eigen::VectorXd input_mean_, input_scale_, inv_block_scale_;
  Eigen::MatrixXd block_center_;  // (n_blocks, d)
  // The standardised inputs, shared by both axes (each scales the differences by its length scales).
  Eigen::MatrixXd inducing_u_;            // (B, d)
  std::vector<Eigen::MatrixXd> block_u_;  // per block (n_b, d): its members' inputs, one per row
  std::vector<int> block_size_;
  std::array<Axis, 2> axes_;
  // Query buffers, sized at construction.
  Eigen::VectorXd u_, ku_, wu_, kb_, c_, g_, r_, work_;
  Eigen::VectorXd block_d2_;  // (n_blocks): BlockOf's squared distances
  double phase_bias_ = 0;
  Eigen::VectorXd phase_weights_, var_bin_start_;  // empty: no calibration
  Eigen::MatrixXd var_scale_;                       // (2, k)
};

}  // namespace ttbot::prediction
