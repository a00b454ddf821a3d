#pragma once
// Per-camera tracking of the opponent's racket by a linear-chain CRF over sub-window
// configurations (Wang et al., "Learning Anticipation Policies for Robot Table Tennis",
// IROS 2011, §III-A). With the model of perception/racket_tracker_model.h, each frame runs the
// forward recursion of the filtered marginal
//
//   P(θ_t | I_1..t) ∝ exp(α·f(I_t, θ_t)) Σ_{|d| ≤ D} exp(β·g(d)) P(θ_{t−1} = θ_t − d | I_1..t−1),
//
// P(θ_1 | I_1) ∝ exp(α·f(I_1, θ_1)) (uniform prior after Reset). One Update:
//   1. weight image α[bin(p)] summed into step × step cells (one table lookup per pixel);
//   2. α·f for every θ from the cells' integral image (racket_crf_grid.h);
//   3. prior = separable convolution of the last marginal with the kernel exp(β·g(d));
//   4. posterior = exp(α·f − max) · prior, normalised (no underflow); MAP = its argmax.
// The window's pixels are kept, so RacketMask() serves the 3-D part (epipolar matching) after
// the frame buffer has moved on. Allocation-free after construction; ~1 ms per 640×480 frame.

#include <Eigen/Core>
#include <opencv2/core.hpp>
#include <vector>

#include "perception/color_palette.h"
#include "perception/racket_crf_grid.h"
#include "perception/racket_tracker_model.h"

namespace ttbot::perception {

class RacketCrfTracker {
 public:
  /// Throws std::invalid_argument (naming the field) for a bad model or image size.
  RacketCrfTracker(const RacketTrackerModel& model, int width, int height);

  /// Forward step with a new frame (8-bit BGR, the constructor's size; else std::invalid_argument).
  void Update(const cv::Mat& bgr);
  /// Forward step without a frame (dropped): the marginal spreads by the pairwise kernel only.
  void Predict();
  /// Uniform prior: the next Update starts a new chain.
  void Reset();

  /// The MAP configuration θ_t as an image rectangle (empty before the first Update).
  cv::Rect window() const;
  /// Centre of window() [pixel].
  Eigen::Vector2d window_centre() const;
  /// Marginal mass within confidence_radius_px of the MAP configuration (per axis), in [0, 1].
  double confidence() const;
  /// Racket pixels inside window(): 255 where α[bin(pixel)] ≥ colour_threshold, else 0.
  /// `mask` gets the window's size once (fixed), so this does not allocate after the first call.
  /// Returns the number of racket pixels.
  int RacketMask(cv::Mat* mask) const;
  /// The same over window() grown by `margin` pixels on every side (a fixed size, shifted to lie in
  /// the image), from the frame `bgr` given to the last Update: a window lagging a fast racket by
  /// a few pixels still holds the whole blade. `rect` receives the region. Allocation-free once
  /// `mask` has that size.
  int RacketMaskAround(const cv::Mat& bgr, int margin, cv::Mat* mask, cv::Rect* rect) const;
  /// Re-centres the marginal at a re-projected 3-D estimate: the pairwise kernel placed on the
  /// configuration whose window centre is nearest `centre_px` (the 3-D part's repair of a camera
  /// whose configuration went wrong).
  void Repair(const Eigen::Vector2d& centre_px);
  /// Continues `previous`'s chain with this tracker's model (a model swapped in while tracking,
  /// rt/racket_perception.h): with the same configuration grid and window size it takes over the
  /// filtered marginal, the MAP configuration and the last window's pixels — so the same model
  /// continues exactly as `previous` would have; otherwise it re-centres on `previous`'s window
  /// (Repair). Stays cold if `previous` has no frame yet. Allocation-free.
  void ContinueFrom(const RacketCrfTracker& previous);

  /// The filtered marginal over the configuration grid, ny × nx, CV_64F, sums to 1.
  const cv::Mat& marginal() const { return marginal_; }
  /// The unary term α·f(I_t, θ) of the last frame, ny × nx, CV_64F.
  const cv::Mat& unary() const { return unary_; }
  const CrfGrid& grid() const { return grid_; }
  const RacketTrackerModel& model() const { return model_; }
  bool has_frame() const { return has_prior_; }

 private:
  void FindMap();

  RacketTrackerModel model_;
  ColorPalette palette_;
  CrfGrid grid_;
  int width_, height_, D_;
  std::vector<float> weight_of_index_;    // α[bin] per colour index
  std::vector<uint8_t> racket_of_index_;  // 255 where α[bin] ≥ threshold
  std::vector<double> kernel_x_, kernel_y_;
  std::vector<double> cells_, integral_, prior_, tmp_;
  cv::Mat unary_, marginal_;
  cv::Mat patch_;  // the MAP window's pixels of the last frame
  bool has_prior_ = false;
  int map_i_ = 0, map_j_ = 0;
};

}  // namespace ttbot::perception
