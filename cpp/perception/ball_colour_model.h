#pragma once
// The ball's colour in a BGR pixel, two quantities:
//   ball-coloured    R ≥ r_min, R − G ≥ Δ_rg, G − B ≥ Δ_gb: an orange hue wedge (red has G ≈ B,
//                    skin and wood have R − G well below the ball's ≈ 140). Brightness drops
//                    both differences together, so the wedge holds on the ball's shaded side.
//   orange level     o = R − B, linear in the pixel. A pixel that the ball covers by a
//                    fraction c over a background b reads c·o_ball + (1 − c)·o_b, so the rise
//                    o − o_b is proportional to c: the weight of a coverage (sub-pixel) centroid.
// The background's o_b comes from perception/ball_background_model.h.

#include <cstdint>

#include "perception/ball_detector_config.h"

namespace ttbot::perception {

struct BallColourModel {
  int min_red, min_rg, min_gb;

  explicit BallColourModel(const BallDetectorConfig& c)
      : min_red(c.min_red), min_rg(c.min_red_minus_green), min_gb(c.min_green_minus_blue) {}

  /// `p` points at B, G, R.
  bool BallColoured(const uint8_t* p) const {
    const int b = p[0], g = p[1], r = p[2];
    // Bitwise & rather than &&: one well-predicted branch per pixel in the full-frame scan.
    return (r >= min_red) & (r - g >= min_rg) & (g - b >= min_gb);
  }
  static int OrangeLevel(const uint8_t* p) { return static_cast<int>(p[2]) - static_cast<int>(p[0]); }
};

}  // namespace ttbot::perception
