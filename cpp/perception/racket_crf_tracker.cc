#include "perception/racket_crf_tracker.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace ttbot::perception {

namespace {
const RacketTrackerModel& Checked(const RacketTrackerModel& m) {
  m.Check();
  return m;
}
}  // namespace

RacketCrfTracker::RacketCrfTracker(const RacketTrackerModel& model, int width, int height)
    : model_(Checked(model)),
      palette_(model.palette),
      grid_(CrfGrid::For(width, height, model.step_px, model.window_cells())),
      width_(width),
      height_(height),
      D_(model.max_displacement_cells()) {
  weight_of_index_.resize(ColorPalette::kCells);
  racket_of_index_.resize(ColorPalette::kCells);
  for (int c = 0; c < ColorPalette::kCells; ++c) {
    const double a = model_.alpha[palette_.BinOfIndex(c)];
    weight_of_index_[c] = static_cast<float>(a);
    racket_of_index_[c] = a >= model_.colour_threshold ? 255 : 0;
  }
  kernel_x_.resize(2 * D_ + 1);
  kernel_y_.resize(2 * D_ + 1);
  for (int d = -D_; d <= D_; ++d) {
    kernel_x_[d + D_] = std::exp(model_.beta[0] * d * d);
    kernel_y_[d + D_] = std::exp(model_.beta[1] * d * d);
  }
  cells_.resize(grid_.cells());
  integral_.resize((grid_.cells_x + 1) * (grid_.cells_y + 1));
  prior_.resize(grid_.size());
  tmp_.resize(grid_.size());
  unary_ = cv::Mat::zeros(grid_.ny, grid_.nx, CV_64F);
  marginal_ = cv::Mat(grid_.ny, grid_.nx, CV_64F, cv::Scalar(1.0 / grid_.size()));
  patch_ = cv::Mat::zeros(model_.window_px, model_.window_px, CV_8UC3);
}

void RacketCrfTracker::Reset() {
  has_prior_ = false;
  marginal_.setTo(1.0 / grid_.size());
}

void RacketCrfTracker::Update(const cv::Mat& bgr) {
  if (bgr.type() != CV_8UC3 || bgr.cols != width_ || bgr.rows != height_)
    throw std::invalid_argument("RacketCrfTracker::Update: expected an 8-bit BGR image of the tracker's size");
  // 1. Weight image summed into cells.
  const int s = grid_.step;
  std::fill(cells_.begin(), cells_.end(), 0.0);
  const float* w = weight_of_index_.data();
  for (int y = 0; y < grid_.cells_y * s; ++y) {
    const uint8_t* p = bgr.ptr<uint8_t>(y);
    double* c = cells_.data() + (y / s) * grid_.cells_x;
    for (int cx = 0; cx < grid_.cells_x; ++cx) {
      float sum = 0.f;
      for (int k = 0; k < s; ++k, p += 3) sum += w[ColorPalette::ColourIndex(p[0], p[1], p[2])];
      c[cx] += sum;
    }
  }
  // 2. Unary α·f for every configuration.
  double* u = unary_.ptr<double>();
  WindowMeans(grid_, cells_.data(), integral_.data(), u);
  // 3.–4. Prior from the last marginal, posterior, normalisation.
  double* m = marginal_.ptr<double>();
  const int n = grid_.size();
  const double u_max = *std::max_element(u, u + n);
  if (has_prior_) {
    SeparableConvolve(m, grid_.nx, grid_.ny, kernel_x_.data(), kernel_y_.data(), D_, tmp_.data(), prior_.data());
  } else {
    std::fill(prior_.begin(), prior_.end(), 1.0);
  }
  double total = 0.0;
  for (int k = 0; k < n; ++k) total += (m[k] = std::exp(u[k] - u_max) * prior_[k]);
  if (!(total > 0) || !std::isfinite(total)) {
    // The prior had no mass where this frame has any (cannot happen with D > 0 unless the
    // weights are extreme): restart the chain from this frame.
    total = 0.0;
    for (int k = 0; k < n; ++k) total += (m[k] = std::exp(u[k] - u_max));
  }
  const double inv = 1.0 / total;
  for (int k = 0; k < n; ++k) m[k] *= inv;
  has_prior_ = true;
  FindMap();
  bgr(window()).copyTo(patch_);  // same size and type: no allocation
}

void RacketCrfTracker::Predict() {
  if (!has_prior_) return;
  double* m = marginal_.ptr<double>();
  SeparableConvolve(m, grid_.nx, grid_.ny, kernel_x_.data(), kernel_y_.data(), D_, tmp_.data(), prior_.data());
  double total = 0.0;
  for (int k = 0; k < grid_.size(); ++k) total += prior_[k];
  for (int k = 0; k < grid_.size(); ++k) m[k] = prior_[k] / total;
  FindMap();
}

void RacketCrfTracker::FindMap() {
  const double* m = marginal_.ptr<double>();
  const int best = static_cast<int>(std::max_element(m, m + grid_.size()) - m);
  map_i_ = best % grid_.nx;
  map_j_ = best / grid_.nx;
}

cv::Rect RacketCrfTracker::window() const {
  if (!has_prior_) return {};
  return {map_i_ * grid_.step, map_j_ * grid_.step, model_.window_px, model_.window_px};
}

Eigen::Vector2d RacketCrfTracker::window_centre() const {
  // Pixel centres are integers, so a window of w pixels from x0 has its centre at x0 + (w − 1)/2.
  return {map_i_ * grid_.step + 0.5 * (model_.window_px - 1), map_j_ * grid_.step + 0.5 * (model_.window_px - 1)};
}

double RacketCrfTracker::confidence() const {
  if (!has_prior_) return 0.0;
  const int r = static_cast<int>(model_.confidence_radius_px / grid_.step);
  double mass = 0.0;
  for (int j = std::max(0, map_j_ - r); j <= std::min(grid_.ny - 1, map_j_ + r); ++j) {
    const double* row = marginal_.ptr<double>(j);
    for (int i = std::max(0, map_i_ - r); i <= std::min(grid_.nx - 1, map_i_ + r); ++i) mass += row[i];
  }
  return std::min(1.0, mass);
}

int RacketCrfTracker::RacketMask(cv::Mat* mask) const {
  mask->create(model_.window_px, model_.window_px, CV_8U);  // no-op once it has this size
  if (!has_prior_) {
    mask->setTo(0);
    return 0;
  }
  int count = 0;
  for (int y = 0; y < patch_.rows; ++y) {
    const uint8_t* p = patch_.ptr<uint8_t>(y);
    uint8_t* o = mask->ptr<uint8_t>(y);
    for (int x = 0; x < patch_.cols; ++x, p += 3) {
      o[x] = racket_of_index_[ColorPalette::ColourIndex(p[0], p[1], p[2])];
      count += o[x] != 0;
    }
  }
  return count;
}

int RacketCrfTracker::RacketMaskAround(const cv::Mat& bgr, int margin, cv::Mat* mask, cv::Rect* rect) const {
  const int size = std::min({model_.window_px + 2 * margin, bgr.cols, bgr.rows});
  mask->create(size, size, CV_8U);  // no-op once it has this size
  if (!has_prior_) {
    mask->setTo(0);
    *rect = {};
    return 0;
  }
  const cv::Rect w = window();
  const int x0 = std::clamp(w.x - margin, 0, bgr.cols - size), y0 = std::clamp(w.y - margin, 0, bgr.rows - size);
  *rect = {x0, y0, size, size};
  int count = 0;
  for (int y = 0; y < size; ++y) {
    const uint8_t* p = bgr.ptr<uint8_t>(y0 + y) + 3 * x0;
    uint8_t* o = mask->ptr<uint8_t>(y);
    for (int x = 0; x < size; ++x, p += 3) {
      o[x] = racket_of_index_[ColorPalette::ColourIndex(p[0], p[1], p[2])];
      count += o[x] != 0;
    }
  }
  return count;
}

void RacketCrfTracker::Repair(const Eigen::Vector2d& centre_px) {
  const double half = 0.5 * (model_.window_px - 1);
  const int ci = std::clamp(static_cast<int>(std::lround((centre_px.x() - half) / grid_.step)), 0, grid_.nx - 1);
  const int cj = std::clamp(static_cast<int>(std::lround((centre_px.y() - half) / grid_.step)), 0, grid_.ny - 1);
  double total = 0.0;
  for (int j = 0; j < grid_.ny; ++j) {
    double* row = marginal_.ptr<double>(j);
    const int dj = j - cj;
    for (int i = 0; i < grid_.nx; ++i) {
      const int di = i - ci;
      row[i] = (std::abs(di) <= D_ && std::abs(dj) <= D_) ? kernel_x_[di + D_] * kernel_y_[dj + D_] : 0.0;
      total += row[i];
    }
  }
  for (int j = 0; j < grid_.ny; ++j) {
    double* row = marginal_.ptr<double>(j);
    for (int i = 0; i < grid_.nx; ++i) row[i] /= total;
  }
  has_prior_ = true;
  map_i_ = ci;
  map_j_ = cj;
}

void RacketCrfTracker::ContinueFrom(const RacketCrfTracker& previous) {
  if (!previous.has_prior_) return Reset();
  const CrfGrid& g = previous.grid_;
  const bool same_grid = g.step == grid_.step && g.window_cells == grid_.window_cells && g.nx == grid_.nx &&
                         g.ny == grid_.ny && previous.model_.window_px == model_.window_px;
  if (!same_grid) return Repair(previous.window_centre());
  previous.marginal_.copyTo(marginal_);  // same sizes and types: no allocation
  previous.unary_.copyTo(unary_);
  previous.patch_.copyTo(patch_);
  has_prior_ = true;
  map_i_ = previous.map_i_;
  map_j_ = previous.map_j_;
}

}  // namespace ttbot::perception
