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

// A calibration's text reads as its file does (the fuzz target tests/fuzz/calibration_fuzz.cc
// reads texts), and its errors name the source given.
TEST(CalibrationIo, TextReadsAsItsFile) {
  const std::string dir = TempDir(), path = dir + "/cam.yaml";
  const sim::CameraRig rig;
  CameraModel c = CameraModel::FromConfig(rig.ball_cameras[1]);
  c.distortion = {-0.2, 0.05, 1e-3, -1e-3, 0.01};
  WriteCalibration(path, "cam", c);
  std::ifstream in(path);
  const std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  std::string name;
  const CameraModel a = ReadCalibration(path), b = ParseCalibration(text, "text", &name);
  EXPECT_EQ(name, "cam");
  EXPECT_EQ(b.fx, a.fx);
  EXPECT_EQ(b.cy, a.cy);
  EXPECT_EQ(b.distortion, a.distortion);
  EXPECT_EQ(b.R, a.R);
  EXPECT_EQ(b.t, a.t);
  std::string t1 = text;
  t1.replace(t1.find("image_height"), std::string("image_height").size(), "image_heigth");
  try {
    ParseCalibration(t1, "the text");
    FAIL() << "no error";
  } catch (const std::runtime_error& e) {
    EXPECT_EQ(std::string(e.what()), "the text: image_height: missing or not an integer");
  }
  std::filesystem::remove_all(dir);
}

// Found by tests/fuzz/calibration_fuzz.cc: a file whose top level is not a mapping made
// FileStorage's key lookup throw cv::Exception past the (then OpenCV) reader (ttbot-rt exited 1
// with OpenCV's assertion text, naming neither the file nor a key).
TEST(CalibrationIo, ATopLevelThatIsNotAMappingNamesTheFile) {
  const char kFound[] = "%YAML:1.0\n--camera_\x8e""atrix: !!opencv-mat\xff""\x00""rhx\n   .5969261394882484e+00 ]\n";
  const std::string found(kFound, sizeof kFound - 1);  // with its NUL byte
  // FileStorage looked a key missing from the first document up in every later one, so a later
  // document that is not a mapping asserted as well (found by the fuzzer in make test's run); the
  // reader reads the first document only.
  const std::string second_not_a_map = "%YAML:1.0\n---\ncamera_name: cam\n...\n---\n- 1\n";
  for (const std::string& text : {std::string("%YAML:1.0\n---\n[1, 2]\n"), found, second_not_a_map}) {
    try {
      ParseCalibration(text, "cam.yaml");
      FAIL() << "no error";
    } catch (const std::runtime_error& e) {
      EXPECT_EQ(std::string(e.what()).rfind("cam.yaml: ", 0), 0u) << e.what();
    }
  }
}

// Found by tests/fuzz/calibration_fuzz.cc: "cols:,5" declared a matrix of 2^31 columns, which
// OpenCV's reader allocated (16 GB) before reading its five values. The declared size is checked
// before any value is read, and a count of values that is not the declared one is refused.
TEST(CalibrationIo, AMatrixDeclaredOfTheWrongSizeIsRefusedUnread) {
  const std::string dir = TempDir(), path = dir + "/cam.yaml";
  const sim::CameraRig rig;
  WriteCalibration(path, "cam", CameraModel::FromConfig(rig.ball_cameras[0]));
  std::ifstream in(path);
  const std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  const std::string prefix = "cam.yaml: distortion_coefficients: ";
  const std::size_t at = text.find("cols: 5");
  ASSERT_NE(at, std::string::npos);
  for (const auto& [cols, error] : {std::pair{"cols: five", "expected 1x5 values, got no integer rows and cols"},
                                    std::pair{"cols: 2000000000", "expected 1x5 values, got 1x2000000000"},
                                    std::pair{"cols: 4", "expected 1x5 values, got 1x4"}}) {
    std::string t = text;
    t.replace(at, 7, cols);
    try {
      ParseCalibration(t, "cam.yaml");
      FAIL() << "no error";
    } catch (const std::runtime_error& e) {
      EXPECT_EQ(std::string(e.what()), prefix + error);
    }
  }
  // Five values declared, four given; a value that is not a number.
  const std::size_t data = text.find("[ 0., 0., 0., 0., 0. ]");
  ASSERT_NE(data, std::string::npos);
  for (const auto& [values, error] : {std::pair{"[ 0., 0., 0., 0. ]", "expected 1x5 values, got 4 values"},
                                      std::pair{"[ 0., 0., x, 0., 0. ]", "data[2]: not a number"},
                                      std::pair{"[ 0., 0., .inf, 0., 0. ]", "not finite"}}) {
    std::string t = text;
    t.replace(data, std::string("[ 0., 0., 0., 0., 0. ]").size(), values);
    try {
      ParseCalibration(t, "cam.yaml");
      FAIL() << "no error";
    } catch (const std::runtime_error& e) {
      EXPECT_EQ(std::string(e.what()), prefix + error);
    }
  }
  std::filesystem::remove_all(dir);
}

// Found by tests/fuzz/calibration_fuzz.cc's nightly run: on these 141 bytes OpenCV 4.6's
// cv::FileStorage parser never returned (the fuzzer's timeout), so a broken calibration file hung
// ttbot-rt at start. The reader is yaml-cpp's now, which refuses the text at once.
TEST(CalibrationIo, TheTextThatHungOpenCvsParserIsRefused) {
  const char kFound[] =
      "%YAML:1.0e: `a\366\226\222\236\230\232\240\216%YAidth:280 !!opev\n"
      "   rows:05570#\n"
      "   cML:ols: 3888\n"
      " 1.0-era_matrix: !!opev\n"
      "   rows:05570#\n"
      "   cML:ols: 3888\n"
      " 1.0-\n"
      "r:\n"
      " a%";
  const std::string found(kFound, sizeof kFound - 1);
  ASSERT_EQ(found.size(), 141u);
  try {
    ParseCalibration(found, "cam.yaml");
    FAIL() << "no error";
  } catch (const std::runtime_error& e) {
    EXPECT_EQ(std::string(e.what()).rfind("cam.yaml: not a YAML file (", 0), 0u) << e.what();
  }
}

// A file far larger than a calibration is refused before it is parsed.
TEST(CalibrationIo, AHugeFileIsRefusedUnparsed) {
  const std::string dir = TempDir(), path = dir + "/cam.yaml";
  Write(path, "camera_name: x\n#" + std::string(2u << 20, 'a') + "\n");
  EXPECT_NE(ErrorOf(path).find("larger than a calibration"), std::string::npos) << ErrorOf(path);
  std::filesystem::remove_all(dir);
}

// Found by tests/fuzz/calibration_fuzz.cc: OpenCV 4.6's parser threw std::length_error on this
// text, which went past the reader's catch of cv::Exception (kept for the yaml-cpp reader).
TEST(CalibrationIo, AnyErrorOfTheParserNamesTheFile) {
  const std::string found = "%YAML:1.0\n"
      "---\n"
      "camera_name: ball_cam_0\n"
      "image_width: 640\n"
      "im\x9f""ge_height: 480\n"
      "camera_matrix: !!opencv-matrix\n"
      "   rows: 2\n"
      "   cols: 3\n"
      "   dt: d\n"
      "   data: [ 4.1569219381653056e+02, 0., 3.1950000000000000e+02, 0.,\n"
      "       4.1569219381653056e+02, 2.3950000000000000e+02, 0., 0., 1. ]\n"
      "distortion_coefficients: !!opencv-matrix\n"
      "   rows: 1\n"
      "   cols: 5\n"
      "   dt: d\n"
      "   :aadt [ 0., 0., 0., 0.\xff""\xff"", 0. ]\n"
      "rotation_matrix: !!opencv-matrix\n"
      "   rows: 3\n"
      "   cols: 3\n"
      "   dt: d\n"
      "   data: [ -7.0710678118654757e-01, -7.0710678118654757e-01, 0.,\n"
      "       -4.2473462376432153e-01, 4.247346237643215533220267005868e-01,\n"
      "       -5.6533220267005868e-01, -6.0066546533693732e-01 ]\n"
      "translation_vector: !!opencv-matrix\n"
      "   rows: 3\n"
      "   cols: 1\n"
      "   dt: d\n"
      "   data: [ -2.800000141303783e-01, 5.4965657193029882e-01,\n"
      "       3.5969261394882484e+00 ]\n"
      "";
  try {
    ParseCalibration(found, "cam.yaml");
    FAIL() << "no error";
  } catch (const std::runtime_error& e) {
    EXPECT_EQ(std::string(e.what()).rfind("cam.yaml: ", 0), 0u) << e.what();
  }
}

}  // namespace
}  // namespace ttbot::perception
