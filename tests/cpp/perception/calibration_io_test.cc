// Camera calibrations in OpenCV's FileStorage YAML: the rig's cameras round-trip exactly, a file
// in OpenCV's documented layout (written by hand here) loads to its numbers, and bad files are
// reported with the file and the key.
#include "perception/calibration_io.h"

#include <gtest/gtest.h>

#include <cstdio>
#include <filesystem>
#include <fstream>

#include "sim/world/camera_rig.h"

namespace ttbot::perception {
namespace {

std::string TempDir() {
  const auto d = std::filesystem::temp_directory_path() / ("ttbot_calib_" + std::to_string(::getpid()));
  std::filesystem::create_directories(d);
  return d.string();
}

void Write(const std::string& path, const std::string& text) { std::ofstream(path) << text; }

TEST(CalibrationIo, RigCamerasRoundTripExactly) {
  const std::string dir = TempDir();
  const sim::CameraRig rig;
  for (const auto& cfg : rig.ball_cameras) {
    const CameraModel c = CameraModel::FromConfig(cfg, {-0.21, 0.06, 8e-4, -5e-4, -0.01});
    const std::string path = dir + "/" + cfg.name + ".yaml";
    WriteCalibration(path, cfg.name, c);
    std::string name;
    const CameraModel back = ReadCalibration(path, &name);
    EXPECT_EQ(name, cfg.name);
    EXPECT_EQ(back.width, c.width);
    EXPECT_EQ(back.height, c.height);
    EXPECT_EQ(back.fx, c.fx);
    EXPECT_EQ(back.fy, c.fy);
    EXPECT_EQ(back.cx, c.cx);
    EXPECT_EQ(back.cy, c.cy);
    EXPECT_EQ(back.distortion, c.distortion);
    EXPECT_EQ(back.R, c.R);
    EXPECT_EQ(back.t, c.t);
  }
  const auto paths = WriteRigCalibrations(dir + "/rig", rig.opponent_cameras);
  ASSERT_EQ(paths.size(), rig.opponent_cameras.size());
  for (const auto& p : paths) EXPECT_NO_THROW(ReadCalibration(p));
  std::filesystem::remove_all(dir);
}

TEST(CalibrationIo, ReadsOpenCvsLayout) {
  const std::string dir = TempDir(), path = dir + "/cam.yaml";
  Write(path,
        "%YAML:1.0\n---\ncamera_name: \"lab_cam\"\nimage_width: 640\nimage_height: 480\n"
        "camera_matrix: !!opencv-matrix\n   rows: 3\n   cols: 3\n   dt: d\n"
        "   data: [ 812.5, 0., 319.25, 0., 810.0, 241.75, 0., 0., 1. ]\n"
        "distortion_coefficients: !!opencv-matrix\n   rows: 1\n   cols: 5\n   dt: d\n"
        "   data: [ -0.25, 0.125, 0.001, -0.002, 0.03 ]\n"
        "rotation_matrix: !!opencv-matrix\n   rows: 3\n   cols: 3\n   dt: d\n"
        "   data: [ 0., -1., 0., 0., 0., -1., 1., 0., 0. ]\n"
        "translation_vector: !!opencv-matrix\n   rows: 3\n   cols: 1\n   dt: d\n   data: [ 0.1, -0.2, 2.5 ]\n");
  std::string name;
  const CameraModel c = ReadCalibration(path, &name);
  EXPECT_EQ(name, "lab_cam");
  EXPECT_EQ(c.fx, 812.5);
  EXPECT_EQ(c.fy, 810.0);
  EXPECT_EQ(c.cx, 319.25);
  EXPECT_EQ(c.cy, 241.75);
  EXPECT_EQ(c.distortion, (std::array<double, 5>{-0.25, 0.125, 0.001, -0.002, 0.03}));
  EXPECT_EQ(c.R(0, 1), -1.0);
  EXPECT_EQ(c.R(2, 0), 1.0);
  EXPECT_EQ(c.t, Eigen::Vector3d(0.1, -0.2, 2.5));
  // The camera looks along world +x: a point 3 m ahead on its axis lands on the principal point.
  Eigen::Vector2d p;
  ASSERT_TRUE(c.Project(c.Center() + 3.0 * c.R.row(2).transpose(), &p));
  EXPECT_NEAR(p.x(), c.cx, 1e-9);
  EXPECT_NEAR(p.y(), c.cy, 1e-9);
  std::filesystem::remove_all(dir);
}

std::string ErrorOf(const std::string& path) {
  try {
    ReadCalibration(path);
  } catch (const std::runtime_error& e) {
    return e.what();
  }
  return "";
}

TEST(CalibrationIo, BadFilesNameTheFileAndKey) {
  const std::string dir = TempDir();
  EXPECT_EQ(ErrorOf(dir + "/none.yaml"), dir + "/none.yaml: no such calibration file");
  const sim::CameraRig rig;
  const std::string good = dir + "/good.yaml";
  WriteCalibration(good, "c", CameraModel::FromConfig(rig.ball_cameras[0]));
  std::ifstream in(good);
  const std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  // Without the distortion.
  const std::string no_dist = dir + "/no_dist.yaml";
  std::string t1 = text;
  t1.replace(t1.find("distortion_coefficients"), std::string("distortion_coefficients").size(), "distortion_coeffs");
  Write(no_dist, t1);
  EXPECT_EQ(ErrorOf(no_dist), no_dist + ": distortion_coefficients: missing");
  // A rotation that is not one.
  const std::string bad_rot = dir + "/bad_rot.yaml";
  CameraModel c = CameraModel::FromConfig(rig.ball_cameras[0]);
  c.R(0, 0) += 0.5;
  WriteCalibration(bad_rot, "c", c);
  EXPECT_EQ(ErrorOf(bad_rot), bad_rot + ": rotation_matrix: not a rotation");
  // Not FileStorage at all.
  const std::string junk = dir + "/junk.yaml";
  Write(junk, "just: [text\n");
  EXPECT_NE(ErrorOf(junk).find(junk + ": "), std::string::npos);
  std::filesystem::remove_all(dir);
}

}  // namespace
}  // namespace ttbot::perception
