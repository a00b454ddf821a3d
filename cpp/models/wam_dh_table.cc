#include "models/wam_dh_table.h"

namespace ttbot::models {

Eigen::Isometry3d DhFixedPart(const DhRow& row) {
  Eigen::Isometry3d t = Eigen::Isometry3d::Identity();
  t.translation() << row.a, 0.0, row.d;
  t.linear() = Eigen::AngleAxisd(row.alpha, Eigen::Vector3d::UnitX()).toRotationMatrix();
  return t;
}

}  // namespace ttbot::models
