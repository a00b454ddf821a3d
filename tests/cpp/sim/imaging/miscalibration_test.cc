// The miscalibration fault against its definition: the believed camera's centre is exactly the
// offset away (1 cm), its orientation exactly the rotation's angle (0.5°) away, in the documented
// directions (camera frame: 1 cm to the camera's right; rays turned to its right), intrinsics kept.
#include "sim/imaging/miscalibration.h"

#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cmath>

#include "sim/imaging/camera_faults.h"
#include "sim/world/camera_rig.h"

namespace ttbot::sim {
namespace {

TEST(Miscalibration, DefaultIsOneCentimetreAndHalfADegree) {
  const CameraFaultsConfig f;  // the defaults are the "1 cm / 0.5° off"
  for (const auto& cfg : CameraRig{}.ball_cameras) {
    const perception::CameraModel truth = perception::CameraModel::FromConfig(cfg, {-0.2, 0.05, 1e-3, -1e-3, 0.0});
    const perception::CameraModel bad = Miscalibrate(truth, f.miscalibration_offset_m, f.miscalibration_rotation_deg);
    EXPECT_NEAR((bad.Center() - truth.Center()).norm(), 0.01, 1e-12);
    const double angle = Eigen::AngleAxisd(bad.R * truth.R.transpose()).angle();
    EXPECT_NEAR(angle * 180.0 / M_PI, 0.5, 1e-9);
    // Directions: the centre moved along the true camera's x (its right); the optical axis turned
    // toward its right by 0.5°, about its y axis.
    const Eigen::Vector3d right = truth.R.row(0).transpose(), down = truth.R.row(1).transpose();
    EXPECT_NEAR((bad.Center() - truth.Center()).dot(right), 0.01, 1e-12);
    const Eigen::Vector3d axis = truth.R.row(2).transpose(), bad_axis = bad.R.row(2).transpose();
    EXPECT_NEAR(std::asin(bad_axis.dot(right)) * 180.0 / M_PI, 0.5, 1e-9);
    EXPECT_NEAR(bad_axis.dot(down), 0.0, 1e-12);
    EXPECT_NEAR(std::acos(std::min(1.0, bad_axis.dot(axis))) * 180.0 / M_PI, 0.5, 1e-6);
    EXPECT_EQ(bad.fx, truth.fx);
    EXPECT_EQ(bad.cx, truth.cx);
    EXPECT_EQ(bad.distortion, truth.distortion);
    // A point on the true optical axis projects left of the centre in the believed camera, by f tan 0.5°.
    Eigen::Vector2d px;
    ASSERT_TRUE(bad.Project(truth.Center() + 3.0 * axis, &px));
    EXPECT_LT(px.x(), truth.cx - 0.9 * truth.fx * std::tan(0.5 * M_PI / 180.0));
  }
}

TEST(Miscalibration, ZeroIsTheTruth) {
  const perception::CameraModel truth = perception::CameraModel::FromConfig(CameraRig{}.ball_cameras[0]);
  const perception::CameraModel same = Miscalibrate(truth, {0, 0, 0}, {0, 0, 0});
  EXPECT_LT((same.R - truth.R).norm(), 1e-15);
  EXPECT_LT((same.t - truth.t).norm(), 1e-15);
}

}  // namespace
}  // namespace ttbot::sim
