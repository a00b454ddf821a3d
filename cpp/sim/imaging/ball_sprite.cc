#include "sim/imaging/ball_sprite.h"

#include <algorithm>
#include <cmath>

namespace ttbot::sim {

BallSprite::BallSprite(int supersample)
    : ss_(supersample), coverage_(kMaxSide * kMaxSide), light_(kMaxSide * kMaxSide) {}

PixelRect BallSprite::Draw(const BallSample* s, int n, const Eigen::Vector3d& light_cam, const double* bgr,
                           double ambient, double diffuse, Canvas* canvas, double* visible_fraction) {
  *visible_fraction = 0.0;
  double xlo = 1e9, ylo = 1e9, xhi = -1e9, yhi = -1e9, depth = 0;
  for (int k = 0; k < n; ++k) {
    xlo = std::min(xlo, s[k].centre.x() - s[k].radius_px), xhi = std::max(xhi, s[k].centre.x() + s[k].radius_px);
    ylo = std::min(ylo, s[k].centre.y() - s[k].radius_px), yhi = std::max(yhi, s[k].centre.y() + s[k].radius_px);
    depth += s[k].depth / n;
  }
  PixelRect roi = PixelRect::Around(xlo - 1, ylo - 1, xhi + 1, yhi + 1, canvas->width(), canvas->height());
  roi.x1 = std::min(roi.x1, roi.x0 + kMaxSide);
  roi.y1 = std::min(roi.y1, roi.y0 + kMaxSide);
  if (roi.empty()) return roi;
  const int w = roi.x1 - roi.x0, h = roi.y1 - roi.y0;
  std::fill(coverage_.begin(), coverage_.begin() + w * h, 0.0f);
  std::fill(light_.begin(), light_.begin() + w * h, 0.0f);

  // Sub-pixel sample offsets: centres of an ss × ss grid over the pixel [−½, ½]².
  const double step = 1.0 / ss_, first = -0.5 + 0.5 * step;
  for (int k = 0; k < n; ++k) {
    const double r = s[k].radius_px, r2 = r * r, inv_r = 1.0 / r;
    const PixelRect box = PixelRect::Around(s[k].centre.x() - r - 1, s[k].centre.y() - r - 1, s[k].centre.x() + r + 1,
                                            s[k].centre.y() + r + 1, canvas->width(), canvas->height());
    for (int y = std::max(box.y0, roi.y0); y < std::min(box.y1, roi.y1); ++y)
      for (int x = std::max(box.x0, roi.x0); x < std::min(box.x1, roi.x1); ++x) {
        float covered = 0, lit = 0;
        const double cx = x - s[k].centre.x(), cy = y - s[k].centre.y(), c2 = cx * cx + cy * cy;
        if (c2 >= (r + 0.71) * (r + 0.71)) continue;  // the whole pixel is outside the disc
        if (r > 0.71 && c2 <= (r - 0.71) * (r - 0.71)) {
          // Wholly inside: all samples covered; the shading varies slowly, so its value at the
          // pixel centre stands for the samples' mean (the coverage, which the centroid reads, is exact).
          const double nx = cx * inv_r, ny = cy * inv_r, nz = -std::sqrt(std::max(0.0, 1.0 - c2 / r2));
          const double cos_light = nx * light_cam.x() + ny * light_cam.y() + nz * light_cam.z();
          covered = static_cast<float>(ss_ * ss_);
          lit = covered * static_cast<float>(ambient + diffuse * std::max(0.0, cos_light));
        } else {
          for (int j = 0; j < ss_; ++j) {
            const double dy = cy + first + j * step;
            for (int i = 0; i < ss_; ++i) {
              const double dx = cx + first + i * step;
              const double d2 = dx * dx + dy * dy;
              if (d2 >= r2) continue;
              const double nx = dx * inv_r, ny = dy * inv_r, nz = -std::sqrt(std::max(0.0, 1.0 - d2 / r2));
              const double cos_light = nx * light_cam.x() + ny * light_cam.y() + nz * light_cam.z();
              covered += 1;
              lit += static_cast<float>(ambient + diffuse * std::max(0.0, cos_light));
            }
          }
        }
        const int idx = (y - roi.y0) * w + (x - roi.x0);
        coverage_[idx] += covered;
        light_[idx] += lit;
      }
  }

  const double per_pixel = static_cast<double>(n) * ss_ * ss_;
  double total = 0, shown = 0;
  double colour[3];
  for (int y = roi.y0; y < roi.y1; ++y) {
    const int8_t* nz = canvas->RowNoise(w);
    for (int x = roi.x0; x < roi.x1; ++x, nz += 3) {
      const int idx = (y - roi.y0) * w + (x - roi.x0);
      if (coverage_[idx] <= 0) continue;
      const double c = coverage_[idx] / per_pixel, brightness = light_[idx] / coverage_[idx];
      total += c;
      if (canvas->Hidden(x, y, depth)) continue;
      shown += c;
      for (int q = 0; q < 3; ++q) colour[q] = brightness * bgr[q];
      canvas->Blend(x, y, c, depth, colour, nz);
    }
  }
  *visible_fraction = total > 0 ? shown / total : 0.0;
  return roi;
}

}  // namespace ttbot::sim
