#include "perception/ball_blob_extractor.h"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <stdexcept>

namespace ttbot::perception {

BallBlobExtractor::BallBlobExtractor(int width, int height, const BallDetectorConfig& config)
    : width_(width), height_(height), config_(config), colour_(config), min_rise_(config.min_rise),
      visited_(static_cast<std::size_t>(width) * height, 0), stack_(config.max_area + 16) {}

void BallBlobExtractor::ResetVisited() {
  if (overflow_) {
    std::fill(visited_.begin(), visited_.end(), 0);
  } else {
    for (int i = 0; i < n_grown_; ++i) {
      const ImageBox& b = grown_[i];
      for (int y = b.y0; y < b.y1; ++y) std::memset(visited_.data() + y * width_ + b.x0, 0, b.x1 - b.x0);
    }
  }
  n_grown_ = 0;
  overflow_ = false;
}

bool BallBlobExtractor::Grow(const cv::Mat& bgr, const BallBackgroundModel& bg, int sx, int sy,
                             const ImageBox& limit, BallBlob* out) {
  if (!limit.Contains(sx, sy) || Visited(sx, sy) || !Candidate(bgr.ptr<uint8_t>(sy) + 3 * sx, bg, sx, sy))
    return false;
  // Flood fill, marking at push time so that each pixel enters the stack once; more than
  // max_area pixels is not a ball, and the fill stops there.
  const int cap = config_.max_area + 1;
  int top = 0, area = 0, max_rise = 0;
  double green_ratio = 0;
  ImageBox box{sx, sy, sx + 1, sy + 1};
  visited_[sy * width_ + sx] = 1;
  stack_[top++] = sy * width_ + sx;
  while (top > 0 && area < cap) {
    const int idx = stack_[--top];
    const int x = idx % width_, y = idx / width_;
    const uint8_t* p = bgr.ptr<uint8_t>(y) + 3 * x;
    ++area;
    max_rise = std::max(max_rise, bg.Rise(p, x, y));
    green_ratio += static_cast<double>(p[1]) / std::max(1, static_cast<int>(p[2]));
    box.x0 = std::min(box.x0, x), box.x1 = std::max(box.x1, x + 1);
    box.y0 = std::min(box.y0, y), box.y1 = std::max(box.y1, y + 1);
    for (int dy = -1; dy <= 1; ++dy)
      for (int dx = -1; dx <= 1; ++dx) {
        const int nx = x + dx, ny = y + dy;
        if (!limit.Contains(nx, ny) || visited_[ny * width_ + nx]) continue;
        if (!Candidate(bgr.ptr<uint8_t>(ny) + 3 * nx, bg, nx, ny)) continue;
        if (top >= static_cast<int>(stack_.size())) continue;
        visited_[ny * width_ + nx] = 1;
        stack_[top++] = ny * width_ + nx;
      }
  }
  // Pixels still on the stack were marked: widen the box over them so ResetVisited clears them.
  ImageBox marked = box;
  for (int i = 0; i < top; ++i) {
    const int x = stack_[i] % width_, y = stack_[i] / width_;
    marked.x0 = std::min(marked.x0, x), marked.x1 = std::max(marked.x1, x + 1);
    marked.y0 = std::min(marked.y0, y), marked.y1 = std::max(marked.y1, y + 1);
  }
  if (n_grown_ < kMaxGrown) grown_[n_grown_++] = marked; else overflow_ = true;
  if (area < config_.min_area || area > config_.max_area) return false;
  out->area = area;
  out->box = box;
  out->green_ratio = green_ratio / area;
  Centroid(bgr, bg, max_rise, out);
  return true;
}

void BallBlobExtractor::Centroid(const cv::Mat& bgr, const BallBackgroundModel& bg, int max_rise, BallBlob* b) const {
  const int m = config_.centroid_margin;
  const int x0 = std::max(0, b->box.x0 - m), x1 = std::min(width_, b->box.x1 + m);
  const int y0 = std::max(0, b->box.y0 - m), y1 = std::min(height_, b->box.y1 + m);
  const double floor = config_.weight_floor;
  const double full = std::max(floor + 1.0, config_.full_weight_fraction * max_rise);
  const double inv = 1.0 / (full - floor);
  // Moments about the box corner keep the sums small (better conditioned second moments).
  double s = 0, sx = 0, sy = 0, sxx = 0, syy = 0, sxy = 0;
  for (int y = y0; y < y1; ++y) {
    const uint8_t* p = bgr.ptr<uint8_t>(y) + 3 * x0;
    const double v = y - y0;
    for (int x = x0; x < x1; ++x, p += 3) {
      const double w = std::clamp((bg.Rise(p, x, y) - floor) * inv, 0.0, 1.0);
      if (w <= 0) continue;
      const double u = x - x0;
      s += w, sx += w * u, sy += w * v, sxx += w * u * u, syy += w * v * v, sxy += w * u * v;
    }
  }
  if (s <= 0) s = 1e-9;
  const double mu = sx / s, mv = sy / s;
  const double cxx = std::max(1e-6, sxx / s - mu * mu), cyy = std::max(1e-6, syy / s - mv * mv);
  const double cxy = sxy / s - mu * mv;
  const double mean = 0.5 * (cxx + cyy), diff = std::sqrt(0.25 * (cxx - cyy) * (cxx - cyy) + cxy * cxy);
  const double lmin = std::max(1e-6, mean - diff), lmax = std::max(lmin, mean + diff);
  b->centre = Eigen::Vector2d(x0 + mu, y0 + mv);
  b->radius_px = 2.0 * std::sqrt(lmin);
  b->elongation = std::sqrt(lmax / lmin);
  b->fill = s / (M_PI * 4.0 * std::sqrt(lmax * lmin));
}

}  // namespace ttbot::perception
