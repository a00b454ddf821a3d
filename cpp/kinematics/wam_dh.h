#pragma once
// Kinematics of the 7-DoF Barrett WAM from its DH table (shared/PHYSICS.md, Barrett's published
// kinematics), Spong (standard) convention:
//
//   A_i(θ_i) = Rot_z(θ_i) · Trans_z(d_i) · Trans_x(a_i) · Rot_x(α_i),   i = 1..7
//   world_T_0 = base (the mount),  world_T_i = world_T_{i-1} · A_i(q_i),  world_T_tool = world_T_7 · tool
//
// Joint i turns about the z axis of frame i-1 through its origin. Frame 7 is the flange; the tool
// transform (flange -> racket blade centre, z = blade normal) comes from WamConfig.
// The MuJoCo scene (sim/world/scene_mjcf.h) is built from the same table, so its body frames agree
// with these to rounding (tests/python/test_wam_kinematics.py checks 1e-9).

#include <array>
#include <cmath>

#include <Eigen/Geometry>

#include "models/pose.h"
#include "models/wam_dh_table.h"

namespace ttbot::kinematics {

using models::DhFixedPart;
using models::DhRow;
using models::PoseFromPositionRpy;
using models::RotationFromRpy;
using models::JointVector;
using models::kWamDhTable;
using models::kWamDof;
using models::WamJacobianMatrix;

/// A_i(θ) = Rot_z(θ) · DhFixedPart(row).
Eigen::Isometry3d DhTransform(const DhRow& row, double theta);

/// Poses in the world of frames 0..7 (frame[0] = base, frame[7] = flange) and of the tool.
struct WamFrames {
  std::array<Eigen::Isometry3d, kWamDof + 1> frame;
  Eigen::Isometry3d tool;
};

/// Forward kinematics, allocation-free. q (dim 7) [rad]; base = world_T_0; tool = 7_T_tool.
void WamForwardKinematics(const JointVector& q, const Eigen::Isometry3d& base,
                          const Eigen::Isometry3d& tool, WamFrames* out);

WamFrames WamForwardKinematics(const JointVector& q,
                               const Eigen::Isometry3d& base = Eigen::Isometry3d::Identity(),
                               const Eigen::Isometry3d& tool = Eigen::Isometry3d::Identity());

/// Geometric Jacobian (6×7) of the tool frame's origin p, in world coordinates:
///   [v; ω] = J q̇,   column i = [z_{i-1} × (p − o_{i-1});  z_{i-1}]
/// where z_{i-1}, o_{i-1} are the z axis and origin of frame i-1.
WamJacobianMatrix WamToolJacobian(const WamFrames& frames);

WamJacobianMatrix WamToolJacobian(const JointVector& q,
                                  const Eigen::Isometry3d& base = Eigen::Isometry3d::Identity(),
                                  const Eigen::Isometry3d& tool = Eigen::Isometry3d::Identity());

}  // namespace ttbot::kinematics
