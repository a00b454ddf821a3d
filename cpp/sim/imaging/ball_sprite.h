#pragma once
// The ball in one camera frame, rendered analytically: the projected sphere is a disc (its
// outline's offset from a disc is ~f tanθ α² ≈ 0.02 px for the rig's 3 mm-per-pixel views, far
// below the 0.3 px budget), covered by ss × ss samples per pixel, each lit as the sphere's
// surface point under it would be (Lambertian, light from world +z):
//   n_c = (dx/r, dy/r, −√(1 − (dx² + dy²)/r²)) in the camera frame,  L = a + d max(0, n_c·R e_z).
// Motion blur is the mean over sub-exposure discs at p(t + s), s evenly spread over the
// exposure, so the blurred blob's coverage centroid is the mean of the projected centres:
// the centre at t for straight motion. Nothing allocates after construction.

#include <Eigen/Core>
#include <vector>

#include "sim/imaging/ball_image_config.h"
#include "sim/imaging/canvas.h"

namespace ttbot::sim {

struct BallSample {
  Eigen::Vector2d centre = Eigen::Vector2d::Zero();  ///< projected centre [pixel]
  double radius_px = 0;                              ///< projected radius [pixel]
  double depth = 0;                                  ///< camera-frame z [m]
};

class BallSprite {
 public:
  static constexpr int kMaxSide = 128;  ///< largest ROI side [pixel]; bigger blobs are clipped

  explicit BallSprite(int supersample);

  /// Blends the mean of `n` discs into the canvas with colour `bgr` and the shading above
  /// (`light_cam` = world up in the camera frame). Returns the touched rectangle; the share of
  /// the ball's coverage that the static scene does not hide goes to `visible_fraction`.
  PixelRect Draw(const BallSample* samples, int n, const Eigen::Vector3d& light_cam, const double* bgr,
                 double ambient, double diffuse, Canvas* canvas, double* visible_fraction);

 private:
  int ss_;
  std::vector<float> coverage_, light_;  // per ROI pixel: covered samples, summed brightness
};

}  // namespace ttbot::sim
