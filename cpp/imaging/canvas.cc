#include "imaging/canvas.h"

#include <cmath>
#include <stdexcept>

namespace ttbot::imaging {

Canvas::Canvas(cv::Mat* image, const cv::Mat* static_depth, SensorNoise* noise)
    : image_(image), depth_(static_depth), noise_(noise) {
  if (image->type() != CV_8UC3 || static_depth->type() != CV_32F || image->size() != static_depth->size())
    throw std::invalid_argument("Canvas: image must be CV_8UC3 and static_depth CV_32F of the same size");
}

void Canvas::Blend(int x, int y, double c, double z, const double* bgr, const int8_t* noise3) {
  if (c <= 0.0) return;
  if (Hidden(x, y, z)) return;
  uchar* p = image_->ptr<uchar>(y) + 3 * x;
  for (int k = 0; k < 3; ++k) {
    const double v = (1.0 - c) * p[k] + c * (gain_ * bgr[k] + noise3[k]);
    p[k] = static_cast<uchar>(std::clamp(v + 0.5, 0.0, 255.0));
  }
}

PixelRect Canvas::Capsule(const Eigen::Vector2d& a, double ra, double za, const Eigen::Vector2d& b, double rb,
                          double zb, const double* bgr) {
  const double rmax = std::max(ra, rb) + 1.0;
  const PixelRect box = PixelRect::Around(std::min(a.x(), b.x()) - rmax, std::min(a.y(), b.y()) - rmax,
                                          std::max(a.x(), b.x()) + rmax, std::max(a.y(), b.y()) + rmax, width(), height());
  if (box.empty()) return box;
  const Eigen::Vector2d ab = b - a;
  const double len2 = std::max(ab.squaredNorm(), 1e-12);
  double shaded[3];
  for (int y = box.y0; y < box.y1; ++y) {
    const int8_t* nz = RowNoise(box.x1 - box.x0);
    for (int x = box.x0; x < box.x1; ++x, nz += 3) {
      const Eigen::Vector2d q(x - a.x(), y - a.y());
      const double t = std::clamp(q.dot(ab) / len2, 0.0, 1.0);
      const double r = ra + t * (rb - ra);
      const double dist = (q - t * ab).norm();
      const double c = std::clamp(0.5 - (dist - r), 0.0, 1.0);
      if (c <= 0.0) continue;
      const double rel = std::min(1.0, dist / std::max(r, 0.5));
      const double light = 1.0 - 0.35 * rel * rel;
      for (int k = 0; k < 3; ++k) shaded[k] = light * bgr[k];
      Blend(x, y, c, za + t * (zb - za), shaded, nz);
    }
  }
  return box;
}

PixelRect Canvas::ConvexPolygon(const Eigen::Vector2d* v, int n, double z, const double* bgr) {
  if (n < 3 || n > kMaxPolygon) throw std::invalid_argument("Canvas::ConvexPolygon: 3..32 vertices");
  double xlo = v[0].x(), xhi = xlo, ylo = v[0].y(), yhi = ylo, area2 = 0;
  for (int i = 0; i < n; ++i) {
    const Eigen::Vector2d& p = v[i];
    const Eigen::Vector2d& q = v[(i + 1) % n];
    xlo = std::min(xlo, p.x()), xhi = std::max(xhi, p.x()), ylo = std::min(ylo, p.y()), yhi = std::max(yhi, p.y());
    area2 += p.x() * q.y() - q.x() * p.y();
  }
  const PixelRect box = PixelRect::Around(xlo - 1, ylo - 1, xhi + 1, yhi + 1, width(), height());
  if (box.empty() || std::abs(area2) < 1e-9) return box;
  // Outward unit normals and offsets of the edges: signed distance of q to edge i = n_i·q − o_i.
  Eigen::Vector2d normal[kMaxPolygon];
  double offset[kMaxPolygon];
  const double orient = area2 > 0 ? 1.0 : -1.0;
  for (int i = 0; i < n; ++i) {
    const Eigen::Vector2d e = v[(i + 1) % n] - v[i];
    normal[i] = orient * Eigen::Vector2d(e.y(), -e.x()).normalized();
    offset[i] = normal[i].dot(v[i]);
  }
  for (int y = box.y0; y < box.y1; ++y) {
    const int8_t* nz = RowNoise(box.x1 - box.x0);
    for (int x = box.x0; x < box.x1; ++x, nz += 3) {
      double sd = -1e9;
      for (int i = 0; i < n; ++i) sd = std::max(sd, normal[i].x() * x + normal[i].y() * y - offset[i]);
      Blend(x, y, std::clamp(0.5 - sd, 0.0, 1.0), z, bgr, nz);
    }
  }
  return box;
}

}  // namespace ttbot::imaging
