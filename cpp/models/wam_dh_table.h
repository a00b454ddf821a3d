#pragma once
// The 7-DoF Barrett WAM's DH table (shared/PHYSICS.md, Barrett's published kinematics), Spong
// (standard) convention; the kinematics (kinematics/wam_dh.h), the controller's dynamics model
// and the simulated arm's MJCF are all built from it.

#include <array>
#include <cmath>

#include <Eigen/Geometry>

namespace ttbot::models {

constexpr int kWamDof = 7;
using JointVector = Eigen::Matrix<double, kWamDof, 1>;
using WamJacobianMatrix = Eigen::Matrix<double, 6, kWamDof>;

/// One row of the DH table: α [rad], a [m], d [m]; θ is the joint angle.
struct DhRow {
  double alpha;
  double a;
  double d;
};

/// PHYSICS.md, "Barrett WAM 7-DoF".
inline constexpr std::array<DhRow, kWamDof> kWamDhTable = {{
    {-M_PI / 2, 0.0, 0.0},
    {M_PI / 2, 0.0, 0.0},
    {-M_PI / 2, 0.045, 0.55},
    {M_PI / 2, -0.045, 0.0},
    {-M_PI / 2, 0.0, 0.30},
    {M_PI / 2, 0.0, 0.0},
    {0.0, 0.0, 0.0609},
}};

/// The joint-independent part Trans_z(d) · Trans_x(a) · Rot_x(α) of A_i.
Eigen::Isometry3d DhFixedPart(const DhRow& row);

}  // namespace ttbot::models
