#include "perception/ball_background_model.h"

#include <algorithm>
#include <stdexcept>

namespace ttbot::perception {

BallBackgroundModel::BallBackgroundModel(int width, int height, int shift, int rows_per_frame)
    : width_(width), height_(height), shift_(shift), rows_per_frame_(rows_per_frame),
      level16_(static_cast<std::size_t>(width) * height, 0), saved_row_(width) {
  if (width < 1 || height < 1) throw std::invalid_argument("BallBackgroundModel: width and height must be >= 1");
}

void BallBackgroundModel::Initialise(const cv::Mat& bgr) {
  for (int y = 0; y < height_; ++y) {
    const uint8_t* p = bgr.ptr<uint8_t>(y);
    int16_t* b = level16_.data() + y * width_;
    for (int x = 0; x < width_; ++x, p += 3) b[x] = static_cast<int16_t>((static_cast<int>(p[2]) - p[0]) * 16);
  }
  initialised_ = true;
}

void BallBackgroundModel::Update(const cv::Mat& bgr, const ImageBox* skip, int n) {
  const int end = std::min(height_, next_row_ + rows_per_frame_);
  for (int y = next_row_; y < end; ++y) {
    const uint8_t* p = bgr.ptr<uint8_t>(y);
    int16_t* b = level16_.data() + y * width_;
    // The whole row is updated (a loop the compiler vectorises); skipped segments are put back.
    std::copy(b, b + width_, saved_row_.begin());
    for (int x = 0; x < width_; ++x) {
      const int o16 = (static_cast<int>(p[3 * x + 2]) - p[3 * x]) * 16;
      b[x] = static_cast<int16_t>(b[x] + ((o16 - b[x]) >> shift_));
    }
    for (int k = 0; k < n; ++k) {
      if (y < skip[k].y0 || y >= skip[k].y1) continue;
      const int x0 = std::max(0, skip[k].x0), x1 = std::min(width_, skip[k].x1);
      if (x1 > x0) std::copy(saved_row_.begin() + x0, saved_row_.begin() + x1, b + x0);
    }
  }
  next_row_ = end >= height_ ? 0 : end;
}

}  // namespace ttbot::perception
