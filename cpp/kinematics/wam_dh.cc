#include "kinematics/wam_dh.h"

namespace ttbot::kinematics {

Eigen::Isometry3d DhTransform(const DhRow& row, double theta) {
  // Written out rather than composed: this is the hot path of IK.
  const double ct = std::cos(theta), st = std::sin(theta);
  const double ca = std::cos(row.alpha), sa = std::sin(row.alpha);
  Eigen::Isometry3d t = Eigen::Isometry3d::Identity();
  t.matrix().topLeftCorner<3, 4>() << ct, -st * ca, st * sa, row.a * ct,  //
      st, ct * ca, -ct * sa, row.a * st,                                   //
      0.0, sa, ca, row.d;
  return t;
}

void WamForwardKinematics(const JointVector& q, const Eigen::Isometry3d& base,
                          const Eigen::Isometry3d& tool, WamFrames* out) {
  out->frame[0] = base;
  for (int i = 0; i < kWamDof; ++i) out->frame[i + 1] = out->frame[i] * DhTransform(kWamDhTable[i], q[i]);
  out->tool = out->frame[kWamDof] * tool;
}

WamFrames WamForwardKinematics(const JointVector& q, const Eigen::Isometry3d& base,
                               const Eigen::Isometry3d& tool) {
  WamFrames f;
  WamForwardKinematics(q, base, tool, &f);
  return f;
}

WamJacobianMatrix WamToolJacobian(const WamFrames& frames) {
  WamJacobianMatrix j;
  const Eigen::Vector3d p = frames.tool.translation();
  for (int i = 0; i < kWamDof; ++i) {
    const Eigen::Vector3d z = frames.frame[i].linear().col(2);
    j.col(i).head<3>() = z.cross(p - frames.frame[i].translation());
    j.col(i).tail<3>() = z;
  }
  return j;
}

WamJacobianMatrix WamToolJacobian(const JointVector& q, const Eigen::Isometry3d& base,
                                  const Eigen::Isometry3d& tool) {
  return WamToolJacobian(WamForwardKinematics(q, base, tool));
}

}  // namespace ttbot::kinematics
