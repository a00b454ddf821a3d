#include "sim/imaging/static_scene.h"

#include <Eigen/Core>
#include <algorithm>
#include <cmath>
#include <limits>
#include <vector>

#include "common/random.h"

namespace ttbot::sim {
namespace {

using Eigen::Vector3d;

// A patch painted on a wall (wall 0..3: x = +hx, x = −hx, y = +hy, y = −hy) or on the floor
// (wall 4), in that surface's 2-D coordinates (u along the surface, w = z or the other axis).
struct Patch {
  int wall = 0;
  double u0 = 0, u1 = 0, w0 = 0, w1 = 0;
  Vector3d bgr = Vector3d::Zero();
  int texture = 0;     // 0 plain, 1 stripes, 2 checks, 3 disc (spot or lying ball)
  double period = 0.1; // of stripes and checks [m]
};

Vector3d ToVec(const Bgr& c) { return {c[0], c[1], c[2]}; }

std::vector<Patch> MakePatches(const BallImageConfig& c, const RoomConfig& room, uint64_t seed) {
  common::Rng rng(seed ^ 0x5ce7eULL);
  std::vector<Patch> patches;
  for (int i = 0; i < c.clutter_rectangles; ++i) {
    Patch p;
    p.wall = static_cast<int>(rng.Uniform(0, 4));
    const double half_u = p.wall < 2 ? room.half_y : room.half_x;
    const double w = rng.Uniform(0.2, 1.5), h = rng.Uniform(0.2, 1.8);
    const double u = rng.Uniform(-half_u + w, half_u - w), z = rng.Uniform(0.0, room.height - h);
    p.u0 = u - 0.5 * w, p.u1 = u + 0.5 * w, p.w0 = z, p.w1 = z + h;
    p.bgr = Vector3d(rng.Uniform(20, 230), rng.Uniform(20, 230), rng.Uniform(20, 230));
    p.texture = static_cast<int>(rng.Uniform(0, 3));
    p.period = rng.Uniform(0.03, 0.2);
    patches.push_back(p);
  }
  for (int i = 0; i < c.static_distractors; ++i) {
    Patch p;
    p.texture = 3;
    p.bgr = ToVec(c.distractor_bgr);
    if (i % 2 == 0) {  // a ball lying on the floor around the table
      p.wall = 4;
      const double x = rng.Uniform(-3.5, 3.5), y = (rng.Uniform01() < 0.5 ? -1 : 1) * rng.Uniform(1.0, 2.5);
      p.u0 = x - 0.02, p.u1 = x + 0.02, p.w0 = y - 0.02, p.w1 = y + 0.02;
    } else {  // an orange spot on a wall
      p.wall = static_cast<int>(rng.Uniform(0, 4));
      const double half_u = p.wall < 2 ? room.half_y : room.half_x;
      const double r = rng.Uniform(0.02, 0.06), u = rng.Uniform(-half_u + 0.5, half_u - 0.5);
      const double z = rng.Uniform(0.5, 2.5);
      p.u0 = u - r, p.u1 = u + r, p.w0 = z - r, p.w1 = z + r;
    }
    patches.push_back(p);
  }
  return patches;
}

// Colour of a patch at surface coordinates (u, w); false if (u, w) is outside it.
bool PatchColour(const Patch& p, double u, double w, Vector3d* bgr) {
  if (u < p.u0 || u > p.u1 || w < p.w0 || w > p.w1) return false;
  switch (p.texture) {
    case 1:
      *bgr = (static_cast<int64_t>(std::floor(u / p.period)) & 1) ? p.bgr : 0.6 * p.bgr;
      return true;
    case 2: {
      const int64_t k = static_cast<int64_t>(std::floor(u / p.period) + std::floor(w / p.period));
      *bgr = (k & 1) ? p.bgr : Vector3d(255, 255, 255) - 0.7 * p.bgr;
      return true;
    }
    case 3: {
      const double cu = 0.5 * (p.u0 + p.u1), cw = 0.5 * (p.w0 + p.w1), r = 0.5 * (p.u1 - p.u0);
      if ((u - cu) * (u - cu) + (w - cw) * (w - cw) > r * r) return false;
      *bgr = p.bgr;
      return true;
    }
    default:
      *bgr = p.bgr;
      return true;
  }
}

// Table top colour at (x, y) on its surface: lines of ITTF width.
Vector3d TableColour(const models::TableConfig& t, const BallImageConfig& c, double x, double y) {
  constexpr double kEdgeLine = 0.02, kCentreLine = 0.003;
  const bool line = std::abs(x) > t.half_length() - kEdgeLine || std::abs(y) > t.half_width() - kEdgeLine ||
                    std::abs(y) < 0.5 * kCentreLine;
  return line ? ToVec(c.line_bgr) : ToVec(c.table_bgr);
}

Vector3d FloorColour(const BallImageConfig& c, double x, double y) {
  // Planks 0.15 m wide along x, each a little lighter or darker (a hash of its index).
  const int64_t plank = static_cast<int64_t>(std::floor(y / 0.15));
  const uint64_t h = static_cast<uint64_t>(plank) * 0x9e3779b97f4a7c15ULL;
  const double shade = 0.88 + 0.2 * static_cast<double>((h >> 40) & 0xff) / 255.0;
  const double seam = std::abs(y / 0.15 - std::round(y / 0.15)) < 0.03 ? 0.75 : 1.0;
  return shade * seam * ToVec(c.floor_bgr);
}

}  // namespace

void RenderStaticScene(const perception::CameraModel& cam, const models::TableConfig& table,
                       const BallImageConfig& config, uint64_t seed, cv::Mat* bgr, cv::Mat* depth,
                       const RoomConfig& room) {
  bgr->create(cam.height, cam.width, CV_8UC3);
  depth->create(cam.height, cam.width, CV_32F);
  const std::vector<Patch> patches = MakePatches(config, room, seed);
  const Vector3d C = cam.Center();
  const Eigen::Matrix3d Rt = cam.R.transpose();
  constexpr double kInf = std::numeric_limits<double>::infinity();

  for (int v = 0; v < cam.height; ++v) {
    auto* row = bgr->ptr<cv::Vec3b>(v);
    auto* zrow = depth->ptr<float>(v);
    for (int u = 0; u < cam.width; ++u) {
      const Eigen::Vector2d n = cam.Undistort(Eigen::Vector2d(u, v));
      // Ray C + s d with the camera-frame z component of d equal to 1: s is the depth.
      const Vector3d d = Rt * Vector3d(n.x(), n.y(), 1.0);
      double s_best = kInf;
      Vector3d colour(0, 0, 0);
      auto plane = [&](int axis, double value) {
        if (std::abs(d[axis]) < 1e-12) return kInf;
        const double s = (value - C[axis]) / d[axis];
        return s > 1e-6 ? s : kInf;
      };
      // Table top (seen from above only).
      if (const double s = plane(2, table.height); s < s_best && d.z() < 0) {
        const Vector3d p = C + s * d;
        if (std::abs(p.x()) <= table.half_length() && std::abs(p.y()) <= table.half_width())
          s_best = s, colour = TableColour(table, config, p.x(), p.y());
      }
      // Floor, with balls lying on it.
      if (const double s = plane(2, 0.0); s < s_best) {
        const Vector3d p = C + s * d;
        s_best = s, colour = FloorColour(config, p.x(), p.y());
        for (const Patch& pa : patches)
          if (pa.wall == 4) PatchColour(pa, p.x(), p.y(), &colour);
      }
      // Walls and ceiling.
      const double walls[4][2] = {{0, room.half_x}, {0, -room.half_x}, {1, room.half_y}, {1, -room.half_y}};
      for (int w = 0; w < 4; ++w) {
        const double s = plane(static_cast<int>(walls[w][0]), walls[w][1]);
        if (s >= s_best) continue;
        const Vector3d p = C + s * d;
        if (p.z() < 0 || p.z() > room.height) continue;
        s_best = s;
        colour = ToVec(config.wall_bgr) * (0.85 + 0.15 * p.z() / room.height);  // lit from above
        const double along = w < 2 ? p.y() : p.x();
        for (const Patch& pa : patches)
          if (pa.wall == w) PatchColour(pa, along, p.z(), &colour);
      }
      if (const double s = plane(2, room.height); s < s_best) s_best = s, colour = ToVec(config.wall_bgr) * 1.05;
      // Net: a mesh in front of whatever lies behind it.
      if (const double s = plane(0, 0.0); s < s_best) {
        const Vector3d p = C + s * d;
        if (std::abs(p.y()) <= table.net_half_width() && p.z() >= table.height && p.z() <= table.net_top()) {
          colour = p.z() > table.net_top() - 0.015 ? ToVec(config.line_bgr) : 0.5 * (colour + ToVec(config.net_bgr));
        }
      }
      for (int k = 0; k < 3; ++k) row[u][k] = cv::saturate_cast<uchar>(colour[k]);
      zrow[u] = static_cast<float>(std::isfinite(s_best) ? s_best : 1e6);
    }
  }
}

}  // namespace ttbot::sim
