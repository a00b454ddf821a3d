#include "perception/camera_model.h"

#include <Eigen/Geometry>
#include <cmath>
#include <stdexcept>

namespace ttbot::perception {

CameraModel CameraModel::FromConfig(const models::CameraConfig& c, const std::array<double, 5>& distortion) {
  CameraModel m;
  m.width = c.width;
  m.height = c.height;
  m.fy = 0.5 * c.height / std::tan(0.5 * c.fovy_deg * M_PI / 180.0);
  m.fx = m.fy;
  m.cx = 0.5 * (c.width - 1);
  m.cy = 0.5 * (c.height - 1);
  m.distortion = distortion;
  const Eigen::Vector3d p(c.position.data()), target(c.target.data());
  const Eigen::Vector3d z = (target - p).normalized();  // optical axis
  Eigen::Vector3d x = z.cross(Eigen::Vector3d::UnitZ());  // image right
  if (x.norm() < 1e-9) throw std::invalid_argument("camera " + c.name + " looks straight up or down");
  x.normalize();
  const Eigen::Vector3d y = z.cross(x);  // image down
  m.R.row(0) = x.transpose();
  m.R.row(1) = y.transpose();
  m.R.row(2) = z.transpose();
  m.t = -m.R * p;
  return m;
}

Eigen::Vector2d CameraModel::Distort(const Eigen::Vector2d& n) const {
  const double k1 = distortion[0], k2 = distortion[1], p1 = distortion[2], p2 = distortion[3], k3 = distortion[4];
  const double x = n.x(), y = n.y(), r2 = x * x + y * y;
  const double radial = 1 + r2 * (k1 + r2 * (k2 + r2 * k3));
  return {x * radial + 2 * p1 * x * y + p2 * (r2 + 2 * x * x), y * radial + p1 * (r2 + 2 * y * y) + 2 * p2 * x * y};
}

bool CameraModel::Project(const Eigen::Vector3d& world, Eigen::Vector2d* pixel) const {
  const Eigen::Vector3d c = R * world + t;
  if (c.z() <= 1e-6) return false;
  const Eigen::Vector2d d = Distort(Eigen::Vector2d(c.x() / c.z(), c.y() / c.z()));
  *pixel = Eigen::Vector2d(fx * d.x() + cx, fy * d.y() + cy);
  return true;
}

Eigen::Vector2d CameraModel::Undistort(const Eigen::Vector2d& pixel) const {
  const Eigen::Vector2d d((pixel.x() - cx) / fx, (pixel.y() - cy) / fy);
  Eigen::Vector2d n = d;
  // Fixed point n ← (d − tangential(n)) / radial(n).
  for (int it = 0; it < 50; ++it) {
    const Eigen::Vector2d e = Distort(n) - d;
    if (e.squaredNorm() < 1e-26) break;
    const double k1 = distortion[0], k2 = distortion[1], p1 = distortion[2], p2 = distortion[3], k3 = distortion[4];
    const double x = n.x(), y = n.y(), r2 = x * x + y * y;
    const double radial = 1 + r2 * (k1 + r2 * (k2 + r2 * k3));
    const Eigen::Vector2d tangential(2 * p1 * x * y + p2 * (r2 + 2 * x * x), p1 * (r2 + 2 * y * y) + 2 * p2 * x * y);
    n = (d - tangential) / radial;
  }
  return n;
}

}  // namespace ttbot::perception
