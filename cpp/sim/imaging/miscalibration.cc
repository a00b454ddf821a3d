#include "sim/imaging/miscalibration.h"

#include <Eigen/Geometry>
#include <cmath>

namespace ttbot::sim {

perception::CameraModel Miscalibrate(const perception::CameraModel& truth, const std::array<double, 3>& offset_m,
                                     const std::array<double, 3>& rotation_deg) {
  const Eigen::Vector3d o(offset_m[0], offset_m[1], offset_m[2]);
  const Eigen::Vector3d w = Eigen::Vector3d(rotation_deg[0], rotation_deg[1], rotation_deg[2]) * (M_PI / 180.0);
  const double angle = w.norm();
  const Eigen::Matrix3d exp_w =
      angle > 0 ? Eigen::AngleAxisd(angle, w / angle).toRotationMatrix() : Eigen::Matrix3d::Identity();
  perception::CameraModel c = truth;
  const Eigen::Vector3d centre = truth.Center() + truth.R.transpose() * o;
  c.R = exp_w.transpose() * truth.R;
  c.t = -c.R * centre;
  return c;
}

}  // namespace ttbot::sim
