#include "perception/ball_detector.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace ttbot::perception {

BallDetector::BallDetector(const BallDetectorConfig& config, int width, int height)
    : config_((config.Check(), config)),
      width_(width),
      height_(height),
      background_(width, height, config.background_shift, config.background_rows_per_frame),
      blobs_(width, height, config) {}

void BallDetector::Hint(const Eigen::Vector2d& pixel, double radius_px) {
  hinted_ = pixel.allFinite() && std::isfinite(radius_px);
  hint_ = pixel;
  hint_radius_ = radius_px;
}

void BallDetector::Reset() {
  tracking_ = has_velocity_ = hinted_ = previous_was_full_ = false;
  misses_ = slow_frames_ = n_previous_full_ = 0;
}

double BallDetector::Score(const BallBlob& b, const Eigen::Vector2d* predicted, double sigma) const {
  if (b.radius_px < config_.min_radius_px || b.radius_px > config_.max_radius_px) return 0.0;
  if (b.elongation > config_.max_elongation) return 0.0;
  const double elongation = 1.0 - 0.3 * (b.elongation - 1.0) / std::max(1e-9, config_.max_elongation - 1.0);
  const double fill = std::clamp(1.0 - 2.0 * std::abs(b.fill - 1.0), 0.0, 1.0);
  const double g = (b.green_ratio - config_.expected_green_ratio) / config_.green_ratio_tolerance;
  double score = elongation * fill * std::exp(-0.5 * g * g);
  if (predicted) {
    const double d2 = (b.centre - *predicted).squaredNorm();
    score *= std::exp(-0.5 * d2 / (sigma * sigma));
  }
  return std::clamp(score, 0.0, 1.0);
}

void BallDetector::Search(const cv::Mat& bgr, const ImageBox& seeds, int step, const Eigen::Vector2d* predicted,
                          double sigma) {
  const ImageBox whole{0, 0, width_, height_};
  const BallColourModel colour(config_);
  int grown = 0;
  for (int y = seeds.y0 + step / 2; y < seeds.y1; y += step) {
    const uint8_t* row = bgr.ptr<uint8_t>(y);
    for (int x = seeds.x0 + step / 2; x < seeds.x1; x += step) {
      const uint8_t* p = row + 3 * x;
      if (!colour.BallColoured(p) || blobs_.Visited(x, y)) continue;  // the cheap test first
      BallBlob blob;
      if (!blobs_.Grow(bgr, background_, x, y, whole, &blob)) continue;
      const double score = Score(blob, predicted, sigma);
      if (score >= config_.min_score && n_candidates_ < kMaxCandidates)
        candidates_[n_candidates_++] = {{blob.centre, blob.radius_px, score}, blob.box};
      if (++grown >= config_.max_seeds) return;
    }
  }
}

// Full search: a blob is seen moving if the previous frame's full search had a blob within
// max_jump_px of it but none within static_px; one that appeared from nowhere is not known to
// move yet. Keeps this frame's blobs for the next.
void BallDetector::MarkStatic() {
  for (int i = 0; i < n_candidates_; ++i) {
    Candidate& c = candidates_[i];
    double nearest = 1e18;
    for (int j = 0; j < n_previous_full_; ++j) nearest = std::min(nearest, (previous_full_[j] - c.detection.pixel).norm());
    c.moving = previous_was_full_ && nearest >= config_.static_px && nearest <= config_.max_jump_px;
    if (nearest < config_.static_px) c.detection.score *= config_.static_penalty;
  }
  n_previous_full_ = n_candidates_;
  for (int i = 0; i < n_candidates_; ++i) previous_full_[i] = candidates_[i].detection.pixel;
}

int BallDetector::Detect(const cv::Mat& bgr, BallDetection* out, int max_out) {
  if (bgr.type() != CV_8UC3 || bgr.cols != width_ || bgr.rows != height_)
    throw std::invalid_argument("BallDetector::Detect: image must be CV_8UC3 of " + std::to_string(width_) + "x" +
                                std::to_string(height_));
  if (!background_.initialised()) background_.Initialise(bgr);
  blobs_.ResetVisited();
  n_candidates_ = 0;
  searched_full_ = false;

  // Where the ball should be: the hint, else the track's constant-velocity prediction.
  const bool roi = hinted_ || tracking_;
  Eigen::Vector2d predicted = hinted_ ? hint_ : last_ + (has_velocity_ ? velocity_ : Eigen::Vector2d::Zero());
  const double radius = hinted_ ? hint_radius_ : last_radius_;
  const double motion = hinted_ ? 0.0 : (has_velocity_ ? velocity_.norm() : 0.0);
  if (roi) {
    const double half = std::max<double>(config_.roi_min_half,
                                          config_.roi_radius_factor * radius + config_.roi_motion_factor * motion);
    const ImageBox box{std::max(0, static_cast<int>(std::floor(predicted.x() - half))),
                       std::max(0, static_cast<int>(std::floor(predicted.y() - half))),
                       std::min(width_, static_cast<int>(std::ceil(predicted.x() + half)) + 1),
                       std::min(height_, static_cast<int>(std::ceil(predicted.y() + half)) + 1)};
    if (!box.empty()) Search(bgr, box, 1, &predicted, std::max(2.0, 0.5 * half));
  }
  if (n_candidates_ == 0 && !tracking_) {
    searched_full_ = true;
    Search(bgr, ImageBox{0, 0, width_, height_}, config_.acquire_step, nullptr, 0.0);
    MarkStatic();
  }
  previous_was_full_ = searched_full_;
  std::sort(candidates_.begin(), candidates_.begin() + n_candidates_, [](const Candidate& a, const Candidate& b) {
    return a.moving != b.moving ? a.moving : a.detection.score > b.detection.score;
  });

  // The track follows the best candidate; without one it coasts until lost_after misses.
  // A full search starts a track only on a blob seen moving.
  if (n_candidates_ > 0 && candidates_[0].moving) {
    const Eigen::Vector2d best = candidates_[0].detection.pixel;
    // After misses the coasted velocity stays (last_ was extrapolated, not seen).
    if (tracking_ && misses_ == 0) velocity_ = best - last_;
    has_velocity_ = tracking_;
    last_ = best;
    last_radius_ = candidates_[0].detection.radius_px;
    tracking_ = true;
    misses_ = 0;
    slow_frames_ = has_velocity_ && velocity_.norm() < config_.static_px ? slow_frames_ + 1 : 0;
    if (slow_frames_ >= config_.static_frames) tracking_ = false, has_velocity_ = false, slow_frames_ = 0;
  } else if (tracking_) {
    last_ = predicted;
    if (++misses_ >= config_.lost_after) tracking_ = false, has_velocity_ = false;
  }
  hinted_ = false;

  // The background must not learn the ball, but must learn what stands still.
  int n_skip = 0;
  for (int i = 0; i < n_candidates_; ++i) {
    if (!candidates_[i].moving) continue;
    const int m = 2 + static_cast<int>(std::ceil(candidates_[i].detection.radius_px));
    const ImageBox& b = candidates_[i].box;
    skip_[n_skip++] = {b.x0 - m, b.y0 - m, b.x1 + m, b.y1 + m};
  }
  background_.Update(bgr, skip_.data(), n_skip);

  const int n = std::min(n_candidates_, max_out);
  for (int i = 0; i < n; ++i) out[i] = candidates_[i].detection;
  return n;
}

}  // namespace ttbot::perception
