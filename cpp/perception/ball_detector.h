#pragma once
// Ball candidates in one ball-camera frame (the perception issue, item 2). Runs on real
// images too: it only reads pixels.
//
// Per frame (Detect):
//   the first frame initialises the background model;
//   tracking (or hinted): search a region of interest around the prediction — the hint if one
//     was given, else the last detection plus the last image motion (constant velocity) —
//     pixel by pixel; candidates' scores are weighted by their distance to the prediction.
//     lost_after frames without a candidate end tracking (the prediction keeps moving at the
//     last image velocity meanwhile, which bridges short occlusions);
//   not tracking: a full-frame search on a grid of acquire_step pixels (the smallest ball,
//     radius ≥ acquire_step / √2, always contains a grid point), each hit grown to its blob
//     at full resolution. A blob within static_px of a blob of the previous frame's full
//     search is static — a ball-coloured thing the background has not learned yet, or one
//     that moves slowly (an orange logo on the opponent's shirt) — and its score is cut by
//     static_penalty; one with a blob of the previous frame between static_px and max_jump_px
//     away is seen moving. The best moving blob starts tracking (so acquisition takes two
//     frames: the first cannot tell what moves); a track that stays slower than static_px per
//     frame for static_frames frames is dropped, as a flying ball always moves in the image;
//   blobs: perception/ball_blob_extractor.h (colour + background rise, flood fill, coverage
//     centroid, axes);
//   score in [0, 1] = size (radius within [min, max]) · shape (fill of the fitted ellipse,
//     elongation) · colour (G / R near the ball's) · proximity to the prediction;
//   the background learns one band of rows, except around the moving candidates (static ones
//     are learned, so they fade out).
// Best first. Allocation-free after construction.

#include <Eigen/Core>
#include <array>
#include <cstdint>
#include <opencv2/core.hpp>

#include "perception/ball_background_model.h"
#include "perception/ball_blob_extractor.h"
#include "perception/ball_detection.h"
#include "perception/ball_detector_config.h"

namespace ttbot::perception {

class BallDetector {
 public:
  static constexpr int kMaxCandidates = 32;

  BallDetector(const BallDetectorConfig& config, int width, int height);

  /// Detects ball candidates in `bgr` (CV_8UC3, width × height), best first; returns the
  /// count (≤ max_out). Throws std::invalid_argument on a wrong image type or size.
  int Detect(const cv::Mat& bgr, BallDetection* out, int max_out);
  /// A prediction for the next Detect only (e.g. the filter's, projected into this camera).
  void Hint(const Eigen::Vector2d& pixel, double radius_px);
  /// Forgets the track (the background model stays): the next Detect searches the full frame.
  void Reset();
  /// In ROI mode.
  bool tracking() const { return tracking_; }
  /// The last Detect ran the full-frame search.
  bool searched_full_frame() const { return searched_full_; }
  const BallDetectorConfig& config() const { return config_; }

 private:
  struct Candidate {
    BallDetection detection;
    ImageBox box;
    bool moving = true;  // full search: not near a blob of the previous frame's full search
  };
  void Search(const cv::Mat& bgr, const ImageBox& seeds, int step, const Eigen::Vector2d* predicted, double sigma);
  void MarkStatic();
  double Score(const BallBlob& blob, const Eigen::Vector2d* predicted, double sigma) const;

  BallDetectorConfig config_;
  int width_, height_;
  BallBackgroundModel background_;
  BallBlobExtractor blobs_;
  std::array<Candidate, kMaxCandidates> candidates_{};
  int n_candidates_ = 0;
  std::array<ImageBox, kMaxCandidates> skip_{};
  // The previous frame's full-search blobs (static test).
  std::array<Eigen::Vector2d, kMaxCandidates> previous_full_{};
  int n_previous_full_ = 0;
  bool previous_was_full_ = false;
  int slow_frames_ = 0;
  // Track.
  bool tracking_ = false, has_velocity_ = false, searched_full_ = false;
  int misses_ = 0;
  Eigen::Vector2d last_ = Eigen::Vector2d::Zero(), velocity_ = Eigen::Vector2d::Zero();
  double last_radius_ = 0;
  bool hinted_ = false;
  Eigen::Vector2d hint_ = Eigen::Vector2d::Zero();
  double hint_radius_ = 0;
};

}  // namespace ttbot::perception
