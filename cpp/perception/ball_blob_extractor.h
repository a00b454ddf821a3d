#pragma once
// One ball candidate from a seed pixel: the 8-connected component of pixels that are
// ball-coloured and rise above the background (perception/ball_colour_model.h,
// ball_background_model.h), grown by a flood fill with a preallocated stack (OpenCV's
// connectedComponentsWithStats allocates, so it cannot run in the realtime tick), then a
// sub-pixel centroid over the component's box widened by centroid_margin pixels, with weights
//   w = clamp((rise − floor) / (full − floor), 0, 1),  full = full_weight_fraction · max rise,
// i.e. the fraction of the pixel the ball covers (the rise is linear in it), saturating inside
// the ball so that its shading does not pull the centroid to the lit side. The edge pixels,
// too dark or too mixed to pass the colour test, still count with their partial weight —
// without them the centroid would be quantised to the pixels that pass.
// Weighted second moments give the blob's axes (a uniform disc of radius r has variance r²/4
// along every axis): radius = 2 √λ_min, elongation = √(λ_max / λ_min), fill = Σw / (π a b).

#include <Eigen/Core>
#include <array>
#include <cstdint>
#include <opencv2/core.hpp>
#include <vector>

#include "perception/ball_background_model.h"
#include "perception/ball_colour_model.h"
#include "perception/ball_detector_config.h"

namespace ttbot::perception {

struct BallBlob {
  Eigen::Vector2d centre = Eigen::Vector2d::Zero();  ///< coverage centroid [pixel]
  double radius_px = 0;     ///< minor semi-axis [pixel]
  double elongation = 1;    ///< major / minor semi-axis
  double fill = 1;          ///< weight sum / ellipse area
  double green_ratio = 0;   ///< mean G / R of the ball-coloured pixels
  int area = 0;             ///< ball-coloured pixels
  ImageBox box;             ///< of the ball-coloured pixels
};

class BallBlobExtractor {
 public:
  static constexpr int kMaxGrown = 64;  ///< grows between ResetVisited calls before a full clear

  BallBlobExtractor(int width, int height, const BallDetectorConfig& config);

  /// The seed test: ball-coloured and rising above the background.
  bool Candidate(const uint8_t* p, const BallBackgroundModel& bg, int x, int y) const {
    return colour_.BallColoured(p) && bg.Rise(p, x, y) >= min_rise_;
  }
  bool Visited(int x, int y) const { return visited_[y * width_ + x] != 0; }
  /// Grows the component of (sx, sy) inside `limit`. False if the seed fails the test, was
  /// visited, or the area is outside [min_area, max_area].
  bool Grow(const cv::Mat& bgr, const BallBackgroundModel& bg, int sx, int sy, const ImageBox& limit, BallBlob* out);
  /// Forgets the pixels grown since the last call.
  void ResetVisited();

 private:
  void Centroid(const cv::Mat& bgr, const BallBackgroundModel& bg, int max_rise, BallBlob* blob) const;

  int width_, height_;
  BallDetectorConfig config_;
  BallColourModel colour_;
  int min_rise_;
  std::vector<uint8_t> visited_;
  std::vector<int32_t> stack_;
  std::array<ImageBox, kMaxGrown> grown_{};
  int n_grown_ = 0;
  bool overflow_ = false;
};

}  // namespace ttbot::perception
