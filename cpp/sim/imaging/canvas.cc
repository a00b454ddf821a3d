#include "sim/imaging/canvas.h"

#include <cmath>
#include <stdexcept>

namespace ttbot::sim {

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
  const double reach = rmax + 1.0;  // a pixel farther than this from the segment is not touched
  for (int y = box.y0; y < box.y1; ++y) {
    // Columns of this row within `reach` of the segment: the segment's points whose y lies
    // within reach of the row, widened by reach (a long diagonal limb is a thin band).
    int x0 = box.x0, x1 = box.x1;
    if (std::abs(ab.y()) > 1e-9) {
      double t0 = (y - reach - a.y()) / ab.y(), t1 = (y + reach - a.y()) / ab.y();
      if (t0 > t1) std::swap(t0, t1);
      t0 = std::clamp(t0, 0.0, 1.0), t1 = std::clamp(t1, 0.0, 1.0);
      const double xa = a.x() + t0 * ab.x(), xb = a.x() + t1 * ab.x();
      x0 = std::max(box.x0, static_cast<int>(std::floor(std::min(xa, xb) - reach)));
      x1 = std::min(box.x1, static_cast<int>(std::ceil(std::max(xa, xb) + reach)) + 1);
    }
    if (x1 <= x0) continue;
    // The hot loop of the figure (thousands of pixels per frame): floats, no square root
    // inside the capsule, the blend inlined.
    const int8_t* nz = RowNoise(x1 - x0);
    const float* zrow = depth_->ptr<float>(y);
    uchar* prow = image_->ptr<uchar>(y);
    const float qy = static_cast<float>(y - a.y()), abx = static_cast<float>(ab.x()), aby = static_cast<float>(ab.y());
    const float inv_len2 = static_cast<float>(1.0 / len2), fra = static_cast<float>(ra), dr = static_cast<float>(rb - ra);
    const float fza = static_cast<float>(za), dz = static_cast<float>(zb - za), g = static_cast<float>(gain_);
    const float col[3] = {static_cast<float>(bgr[0]) * g, static_cast<float>(bgr[1]) * g, static_cast<float>(bgr[2]) * g};
    for (int x = x0; x < x1; ++x, nz += 3) {
      const float qx = static_cast<float>(x - a.x());
      const float t = std::clamp((qx * abx + qy * aby) * inv_len2, 0.0f, 1.0f);
      const float r = fra + t * dr;
      const float ex = qx - t * abx, ey = qy - t * aby, d2 = ex * ex + ey * ey;
      if (d2 >= (r + 0.5f) * (r + 0.5f)) continue;
      if (fza + t * dz > zrow[x] + kDepthTolerance) continue;  // behind the table or floor
      const float c = d2 <= (r - 0.5f) * (r - 0.5f) ? 1.0f : std::clamp(0.5f - (std::sqrt(d2) - r), 0.0f, 1.0f);
      const float rel2 = std::min(1.0f, d2 / std::max(r * r, 0.25f));
      const float light = 1.0f - 0.35f * rel2;  // a lit cylinder darkens towards its silhouette
      uchar* p = prow + 3 * x;
      for (int k = 0; k < 3; ++k) {
        const float v = (1.0f - c) * p[k] + c * (light * col[k] + nz[k]);
        p[k] = static_cast<uchar>(std::clamp(v + 0.5f, 0.0f, 255.0f));
      }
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

}  // namespace ttbot::sim
