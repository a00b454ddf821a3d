#include "perception/color_palette.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>

namespace ttbot::perception {

ColorPalette::ColorPalette(const std::vector<std::array<double, 3>>& centres_hsv) {
  if (centres_hsv.empty() || centres_hsv.size() > 255)
    throw std::invalid_argument("palette: needs 1 to 255 centres, got " + std::to_string(centres_hsv.size()));
  for (std::size_t k = 0; k < centres_hsv.size(); ++k) {
    const auto& c = centres_hsv[k];
    if (!std::isfinite(c[0]) || !(c[1] >= 0 && c[1] <= 1) || !(c[2] >= 0 && c[2] <= 1))
      throw std::invalid_argument("palette[" + std::to_string(k) + "]: expected h [deg], s and v in [0, 1]");
    centres_.push_back(Embed({c[0], c[1], c[2]}));
  }
  lut_.resize(kCells);
  const int levels = 1 << kBits, half = 1 << (7 - kBits);
  for (int b = 0; b < levels; ++b)
    for (int g = 0; g < levels; ++g)
      for (int r = 0; r < levels; ++r) {
        const auto q = [&](int v) { return static_cast<uint8_t>((v << (8 - kBits)) + half); };
        lut_[(b << (2 * kBits)) | (g << kBits) | r] = static_cast<uint8_t>(NearestBin(q(b), q(g), q(r)));
      }
}

int ColorPalette::NearestBin(uint8_t b, uint8_t g, uint8_t r) const {
  const Eigen::Vector3d e = EmbedBgr(b, g, r);
  int best = 0;
  double best_d = std::numeric_limits<double>::infinity();
  for (int k = 0; k < size(); ++k) {
    const double d = (centres_[k] - e).squaredNorm();
    if (d < best_d) best_d = d, best = k;
  }
  return best;
}

Eigen::Vector3d ColorPalette::BgrToHsv(double b, double g, double r) {
  // OpenCV's definition (cv::cvtColor COLOR_BGR2HSV, before its scaling to 8 bits).
  const double v = std::max({b, g, r}), mn = std::min({b, g, r}), delta = v - mn;
  const double s = v > 0 ? delta / v : 0.0;
  double h = 0.0;
  if (delta > 0) {
    if (v == r) h = 60.0 * (g - b) / delta;
    else if (v == g) h = 120.0 + 60.0 * (b - r) / delta;
    else h = 240.0 + 60.0 * (r - g) / delta;
    if (h < 0) h += 360.0;
  }
  return {h, s, v / 255.0};
}

Eigen::Vector3d ColorPalette::Embed(const Eigen::Vector3d& hsv) {
  const double h = hsv[0] * M_PI / 180.0, chroma = hsv[1] * hsv[2];
  return {chroma * std::cos(h), chroma * std::sin(h), hsv[2]};
}

}  // namespace ttbot::perception
