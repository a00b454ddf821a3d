#pragma once
// What each pixel's orange level o = R − B (perception/ball_colour_model.h) is without the
// ball: a running average learned while the detector runs, so static ball-coloured things
// (a ball lying on the floor, an orange poster) stop standing out after a while.
//
//   b ← b + (o − b) 2^−shift      (fixed point, b stored × 16 in int16)
//
// Updating every pixel of 640×480 each frame would cost more than the detection budget, so one
// band of rows_per_frame rows is updated per frame, round robin (each pixel every
// height / rows_per_frame frames; with the defaults 40 frames = 0.2 s at 200 fps and a time
// constant of 8 visits ≈ 1.6 s). Rectangles where the ball was just found are skipped, so the
// ball is not learned. The first frame initialises every pixel. Allocation-free after
// construction.

#include <cstdint>
#include <opencv2/core.hpp>
#include <vector>

namespace ttbot::perception {

/// Half-open pixel box [x0, x1) × [y0, y1).
struct ImageBox {
  int x0 = 0, y0 = 0, x1 = 0, y1 = 0;
  bool Contains(int x, int y) const { return x >= x0 && x < x1 && y >= y0 && y < y1; }
  bool empty() const { return x1 <= x0 || y1 <= y0; }
};

class BallBackgroundModel {
 public:
  BallBackgroundModel(int width, int height, int shift, int rows_per_frame);

  bool initialised() const { return initialised_; }
  /// Every pixel from this frame.
  void Initialise(const cv::Mat& bgr);
  /// Learns the next band of rows from `bgr`, except inside the n boxes of `skip`.
  void Update(const cv::Mat& bgr, const ImageBox* skip, int n);
  /// Background orange level at (x, y) [DN].
  int Level(int x, int y) const { return level16_[y * width_ + x] >> 4; }
  /// o(p) − background at (x, y) for the pixel p there.
  int Rise(const uint8_t* p, int x, int y) const {
    return (static_cast<int>(p[2]) - static_cast<int>(p[0])) - Level(x, y);
  }

 private:
  int width_, height_, shift_, rows_per_frame_;
  int next_row_ = 0;
  bool initialised_ = false;
  std::vector<int16_t> level16_;
  std::vector<int16_t> saved_row_;
};

}  // namespace ttbot::perception
