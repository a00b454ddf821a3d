#pragma once
// Anti-aliased drawing of the moving parts of a camera image into a working frame, without
// allocation. Each primitive is rasterised by its 2-D signed distance d (pixels, < 0 inside)
// and blended with coverage clamp(0.5 − d, 0, 1) — the fraction of a pixel-wide box filter
// a straight edge covers —
//   out = (1 − c) out + c (g · colour + noise),
// with g the sensor gain and fresh noise from SensorNoise. A pixel is skipped where the static
// scene (its depth image) lies in front of the primitive, so the table hides what is below it.
// Each primitive returns the rectangle it touched, which the renderer restores before it
// draws that part again.

#include <Eigen/Core>
#include <algorithm>
#include <opencv2/core.hpp>

#include "sim/imaging/sensor_noise.h"

namespace ttbot::sim {

/// Half-open pixel rectangle [x0, x1) × [y0, y1).
struct PixelRect {
  int x0 = 0, y0 = 0, x1 = 0, y1 = 0;
  bool empty() const { return x1 <= x0 || y1 <= y0; }
  static PixelRect Around(double x_lo, double y_lo, double x_hi, double y_hi, int width, int height) {
    PixelRect r;
    r.x0 = std::max(0, static_cast<int>(std::floor(x_lo)));
    r.y0 = std::max(0, static_cast<int>(std::floor(y_lo)));
    r.x1 = std::min(width, static_cast<int>(std::ceil(x_hi)) + 1);
    r.y1 = std::min(height, static_cast<int>(std::ceil(y_hi)) + 1);
    return r;
  }
};

class Canvas {
 public:
  static constexpr int kMaxPolygon = 32;
  static constexpr float kDepthTolerance = 0.03f;  ///< [m] touching the floor is not "behind" it

  /// `image` CV_8UC3 and `static_depth` CV_32F of the same size; all three outlive the canvas.
  Canvas(cv::Mat* image, const cv::Mat* static_depth, SensorNoise* noise);

  void set_gain(double gain) { gain_ = gain; }
  int width() const { return image_->cols; }
  int height() const { return image_->rows; }

  /// A capsule from a (radius ra, depth za) to b (rb, zb) in pixels; radius and depth vary
  /// linearly along it. Shaded as a lit cylinder (darker towards its silhouette).
  PixelRect Capsule(const Eigen::Vector2d& a, double ra, double za, const Eigen::Vector2d& b, double rb,
                    double zb, const double* bgr);
  /// A convex polygon of n ≤ kMaxPolygon vertices (either orientation) at one depth, flat colour.
  PixelRect ConvexPolygon(const Eigen::Vector2d* vertices, int n, double z, const double* bgr);
  /// Blends one pixel: coverage c, colour before gain; `noise3` holds three noise samples.
  void Blend(int x, int y, double c, double z, const double* bgr, const int8_t* noise3);
  /// True where the static scene lies in front of depth z at pixel (x, y).
  bool Hidden(int x, int y, double z) const {
    return static_cast<float>(z) > depth_->ptr<float>(y)[x] + kDepthTolerance;
  }
  /// Noise for a row segment of n pixels.
  const int8_t* RowNoise(int n_pixels) { return noise_->Samples(3 * n_pixels); }

 private:
  cv::Mat* image_;
  const cv::Mat* depth_;
  SensorNoise* noise_;
  double gain_ = 1.0;
};

}  // namespace ttbot::sim
