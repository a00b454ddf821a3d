#pragma once
// Maximum-likelihood training of the racket CRF (Wang et al., IROS 2011, §III-A: α and β learnt
// from labelled frames). For one labelled sequence θ*_1..T of frames I_1..T (model of
// perception/racket_tracker_model.h, u_t(θ) = α·f(I_t, θ), ψ(d) = exp(β·g(d)) on |d| ≤ D):
//
//   log P(θ*_1..T | I) = Σ_t u_t(θ*_t) + Σ_{t≥2} β·g(θ*_t − θ*_{t−1}) − log Z,
//   ∂/∂α = Σ_t [ f(I_t, θ*_t) − E_{γ_t}[f(I_t, θ)] ],
//   ∂/∂β = Σ_{t≥2} [ g(θ*_t − θ*_{t−1}) − E_{ξ_t}[g(θ_t − θ_{t−1})] ],
//
// with the marginals γ_t(θ) and pair marginals ξ_t(θ', θ) from forward–backward with per-frame
// scaling (Rabiner 1989, §V-A): â_t = φ_t·(ψ ∗ â_{t−1}) / c_t, b̂_{t−1} = ψ ∗ (φ_t b̂_t) / c_t,
// φ_t = exp(u_t − max u_t), log Z = Σ_t (log c_t + max u_t), γ_t = â_t b̂_t. Every sum over
// configurations is a window box filter or a separable convolution (racket_crf_grid.h):
//   E_γ[f_k] = (1/A) Σ_p [bin(p) = k] Σ_{θ ∋ p} γ(θ)              (window back-projection),
//   E_ξ[g_x] = Σ_θ φ_t b̂_t(θ) / c_t · ((ψ·d_x²) ∗ â_{t−1})(θ)      (separable: ψ_x d_x² ⊗ ψ_y).
// The Python job (train_racket.py) runs the optimiser on these values; nothing is re-implemented
// there. Frames are stored as crops around the labels (colour index + true-face bit per pixel).

#include <Eigen/Core>
#include <array>
#include <cstdint>
#include <opencv2/core.hpp>
#include <vector>

#include "perception/color_palette.h"
#include "perception/racket_crf_grid.h"

namespace ttbot::perception {

struct RacketCrfSequence {
  static constexpr uint16_t kFaceBit = 0x8000;  ///< pixel of the visible rubber face (truth)
  int camera = 0;
  cv::Rect roi;                        ///< crop in the full image; x, y multiples of the step
  std::vector<cv::Mat> colour;         ///< CV_16U, roi size: ColorPalette::ColourIndex | kFaceBit
  std::vector<Eigen::Vector2i> label;  ///< labelled configuration (i, j) in the crop's grid
  std::vector<cv::Mat> bins;           ///< CV_8U bin images (after SetPalette)
};

class RacketCrfTrainingSet {
 public:
  RacketCrfTrainingSet(int window_px, int step_px, int max_displacement_px);

  /// Adds a sequence; std::invalid_argument if a label is off its grid or moves more than D.
  void Add(RacketCrfSequence sequence);
  /// Maps every stored pixel to its bin (needed before LogLikelihood).
  void SetPalette(const ColorPalette& palette);

  /// Σ over sequences of log P(θ* | I) for (alpha (K), beta); gradients if the pointers are set.
  double LogLikelihood(const std::vector<double>& alpha, const std::array<double, 2>& beta,
                       std::vector<double>* grad_alpha, std::array<double, 2>* grad_beta) const;
  /// One sequence's log P(θ* | I) and its log Z; its gradients are added to *grad_alpha (resized
  /// to K zeros if it has another size) and *grad_beta.
  double SequenceLogLikelihood(int s, const std::vector<double>& alpha, const std::array<double, 2>& beta,
                               std::vector<double>* grad_alpha, std::array<double, 2>* grad_beta,
                               double* log_z = nullptr) const;

  /// Per bin: pixels inside the labelled windows on the true face, and off it (K × 2).
  Eigen::MatrixXd FaceCounts() const;

  const std::vector<RacketCrfSequence>& sequences() const { return sequences_; }
  int frames() const;
  int bins() const { return bins_; }
  int window_px() const { return window_px_; }
  int step_px() const { return step_px_; }
  int max_displacement_cells() const { return D_; }

 private:
  int window_px_, step_px_, D_;
  int bins_ = 0;
  std::vector<RacketCrfSequence> sequences_;
};

}  // namespace ttbot::perception
