#pragma once
// Rigid poses from a position and roll-pitch-yaw angles (the configs' way of writing a mount).

#include <Eigen/Geometry>

namespace ttbot::models {

/// world_R = Rot_z(yaw) · Rot_y(pitch) · Rot_x(roll) (extrinsic x-y-z), the convention of every
/// roll/pitch/yaw triple in the configs.
Eigen::Matrix3d RotationFromRpy(double roll, double pitch, double yaw);

/// Isometry from a position and a roll/pitch/yaw triple (RotationFromRpy).
Eigen::Isometry3d PoseFromPositionRpy(const Eigen::Vector3d& position, double roll, double pitch,
                                      double yaw);

}  // namespace ttbot::models
