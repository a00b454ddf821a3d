#include "kinematics/wam_dh.h"

namespace ttbot::kinematics {

namespace {

// T_i = Rot_z(θ) Trans_z(d) Trans_x(a) Rot_x(α), written out: the hot path of IK and of the plan
// checks. cos α and sin α are the table's constants, passed in so that the forward kinematics
// computes them once (the same std::cos/std::sin values, so the result is bit for bit that of
// DhTransform).
Eigen::Isometry3d DhTransform(const DhRow& row, double ca, double sa, double theta) {
  const double ct = std::cos(theta), st = std::sin(theta);
  Eigen::Isometry3d t = Eigen::Isometry3d::Identity();
  t.matrix().topLeftCorner<3, 4>() << ct, -st * ca, st * sa, row.a * ct,  //
      st, ct * ca, -ct * sa, row.a * st,                                   //
      0.0, sa, ca, row.d;
  return t;
}

struct AlphaTrig {
  double c[kWamDof], s[kWamDof];
  AlphaTrig() {
    for (int i = 0; i < kWamDof; ++i) {
      c[i] = std::cos(kWamDhTable[i].alpha);
      s[i] = std::sin(kWamDhTable[i].alpha);
    }
  }
};

const AlphaTrig& WamAlphaTrig() {
  static const AlphaTrig trig;
  return trig;
}

}  // namespace

Eigen::Isometry3d DhTransform(const DhRow& row, double theta) {
  return DhTransform(row, std::cos(row.alpha), std::sin(row.alpha), theta);
}

void WamForwardKinematics(const JointVector& q, const Eigen::Isometry3d& base,
                          const Eigen::Isometry3d& tool, WamFrames* out) {
  const AlphaTrig& trig = WamAlphaTrig();
  out->frame[0] = base;
  for (int i = 0; i < kWamDof; ++i)
    out->frame[i + 1] = out->frame[i] * DhTransform(kWamDhTable[i], trig.c[i], trig.s[i], q[i]);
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
