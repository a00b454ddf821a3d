#include "perception/calibration_io.h"

#include <Eigen/LU>  // determinant
#include <opencv2/core.hpp>
#include <opencv2/core/persistence.hpp>  // the writer: OpenCV's own FileStorage YAML
#include <yaml-cpp/yaml.h>                  // the reader (see ParseYaml)

#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <stdexcept>

#include "common/atomic_file.h"

namespace ttbot::perception {
namespace {

// A calibration is a few hundred bytes; anything far larger is not one (and is not parsed).
constexpr std::size_t kMaxCalibrationBytes = 1 << 20;

[[noreturn]] void Fail(const std::string& path, const std::string& key, const std::string& what) {
  throw std::runtime_error(path + ": " + key + ": " + what);
}

// An OpenCV matrix node (`!!opencv-matrix`: rows, cols, dt, data), read by yaml-cpp: the declared
// size must be the expected one, and data must hold exactly that many finite numbers. The tag
// and dt are not required (ROS's camera_info YAML has neither); the values are read as double.
Eigen::MatrixXd ReadMatrix(const YAML::Node& root, const std::string& path, const char* key, int rows, int cols) {
  const YAML::Node node = root[key];
  if (!node) Fail(path, key, "missing");
  if (!node.IsMap()) Fail(path, key, "not a matrix (a mapping of rows, cols and data)");
  auto wrong_size = [&](const std::string& got) {
    Fail(path, key, "expected " + std::to_string(rows) + "x" + std::to_string(cols) + " values, got " + got);
  };
  long long r = 0, c = 0;
  try {
    r = node["rows"].as<long long>();
    c = node["cols"].as<long long>();
  } catch (const YAML::Exception&) {  // absent, or not an integer
    wrong_size("no integer rows and cols");
  }
  if (r != rows || c != cols) wrong_size(std::to_string(r) + "x" + std::to_string(c));
  const YAML::Node data = node["data"];
  if (!data || !data.IsSequence()) Fail(path, key, "data: missing or not a list");
  if (data.size() != static_cast<std::size_t>(rows) * cols) wrong_size(std::to_string(data.size()) + " values");
  Eigen::MatrixXd m(rows, cols);
  for (int i = 0; i < rows * cols; ++i) {
    double v = 0.0;
    try {
      v = data[i].as<double>();
    } catch (const YAML::Exception&) {
      Fail(path, key, "data[" + std::to_string(i) + "]: not a number");
    }
    if (!std::isfinite(v)) Fail(path, key, "not finite");
    m(i / cols, i % cols) = v;  // row-major, as OpenCV writes it
  }
  return m;
}

int ReadInt(const YAML::Node& root, const std::string& path, const char* key) {
  const YAML::Node node = root[key];
  try {
    if (node && node.IsScalar()) return node.as<int>();
  } catch (const YAML::Exception&) {
  }
  Fail(path, key, "missing or not an integer");
}

}  // namespace

void WriteCalibration(const std::string& path, const std::string& camera_name, const CameraModel& c) {
  // Into memory, then atomically to `path` (common/atomic_file.h).
  cv::FileStorage fs(".yaml", cv::FileStorage::WRITE | cv::FileStorage::MEMORY | cv::FileStorage::FORMAT_YAML);
  if (!fs.isOpened()) throw std::runtime_error(path + ": OpenCV cannot open a FileStorage to write");
  fs << "camera_name" << camera_name;
  fs << "image_width" << c.width << "image_height" << c.height;
  const cv::Mat K = (cv::Mat_<double>(3, 3) << c.fx, 0, c.cx, 0, c.fy, c.cy, 0, 0, 1);
  cv::Mat D(1, 5, CV_64F);
  for (int i = 0; i < 5; ++i) D.at<double>(0, i) = c.distortion[i];
  cv::Mat R(3, 3, CV_64F), t(3, 1, CV_64F);
  for (int r = 0; r < 3; ++r) {
    t.at<double>(r, 0) = c.t[r];
    for (int k = 0; k < 3; ++k) R.at<double>(r, k) = c.R(r, k);
  }
  fs << "camera_matrix" << K << "distortion_coefficients" << D << "rotation_matrix" << R << "translation_vector" << t;
  common::WriteFileAtomically(path, fs.releaseAndGetString());
}

namespace {

// The reader is yaml-cpp's, not cv::FileStorage: OpenCV 4.6's YAML parser hangs on some malformed
// input (found by tests/fuzz/calibration_fuzz.cc; tests/cpp/perception/calibration_io_test.cc
// keeps the file) and asserts on others. yaml-cpp reads OpenCV's output as it is: the
// `%YAML:1.0` line is a directive it ignores, `!!opencv-matrix` a tag. Only the first document
// of a file is read.
YAML::Node ParseYaml(const std::string& text, const std::string& path) {
  if (text.size() > kMaxCalibrationBytes)
    throw std::runtime_error(path + ": " + std::to_string(text.size()) + " bytes, larger than a calibration (" +
                             std::to_string(kMaxCalibrationBytes) + " at most)");
  try {
    return YAML::Load(text);
  } catch (const YAML::Exception& e) {  // parse errors, and too deep nesting (DeepRecursion)
    throw std::runtime_error(path + ": not a YAML file (" + e.what() + ")");
  }
}

CameraModel ReadFields(const YAML::Node& root, const std::string& path, std::string* camera_name) {
  if (!root.IsMap()) throw std::runtime_error(path + ": not a mapping of calibration keys");
  CameraModel c;
  if (camera_name) {
    const YAML::Node n = root["camera_name"];
    *camera_name = n && n.IsScalar() ? n.Scalar() : std::string();
  }
  c.width = ReadInt(root, path, "image_width");
  c.height = ReadInt(root, path, "image_height");
  if (c.width <= 0 || c.height <= 0) Fail(path, "image_width", "image size must be positive");
  const Eigen::MatrixXd K = ReadMatrix(root, path, "camera_matrix", 3, 3);
  c.fx = K(0, 0);
  c.fy = K(1, 1);
  c.cx = K(0, 2);
  c.cy = K(1, 2);
  if (!(c.fx > 0 && c.fy > 0)) Fail(path, "camera_matrix", "focal lengths must be positive");
  const Eigen::MatrixXd D = ReadMatrix(root, path, "distortion_coefficients", 1, 5);
  for (int i = 0; i < 5; ++i) c.distortion[i] = D(0, i);
  c.R = ReadMatrix(root, path, "rotation_matrix", 3, 3);
  c.t = ReadMatrix(root, path, "translation_vector", 3, 1);
  if ((c.R * c.R.transpose() - Eigen::Matrix3d::Identity()).norm() > 1e-6 || c.R.determinant() < 0)
    Fail(path, "rotation_matrix", "not a rotation");
  return c;
}

CameraModel ReadFrom(const YAML::Node& root, const std::string& path, std::string* camera_name) {
  try {
    return ReadFields(root, path, camera_name);
  } catch (const YAML::Exception& e) {  // any lookup yaml-cpp refuses is the file's error too
    throw std::runtime_error(path + ": not a calibration file (" + e.what() + ")");
  }
}

}  // namespace

CameraModel ReadCalibration(const std::string& path, std::string* camera_name) {
  if (!std::filesystem::is_regular_file(path)) throw std::runtime_error(path + ": no such calibration file");
  std::error_code ec;
  const auto size = std::filesystem::file_size(path, ec);
  if (!ec && size > kMaxCalibrationBytes)
    throw std::runtime_error(path + ": " + std::to_string(size) + " bytes, larger than a calibration (" +
                             std::to_string(kMaxCalibrationBytes) + " at most)");
  std::ifstream in(path, std::ios::binary);
  if (!in) throw std::runtime_error(path + ": cannot be opened");
  std::ostringstream text;
  text << in.rdbuf();
  return ReadFrom(ParseYaml(text.str(), path), path, camera_name);
}

CameraModel ParseCalibration(const std::string& text, const std::string& source, std::string* camera_name) {
  return ReadFrom(ParseYaml(text, source), source, camera_name);
}

namespace {

std::string RigCalibrationPath(const std::string& dir, const models::CameraConfig& camera) {
  return (std::filesystem::path(dir) / (camera.name + ".yaml")).string();
}

}  // namespace

std::vector<std::string> WriteRigCalibrations(const std::string& dir, const std::vector<models::CameraConfig>& cameras) {
  std::filesystem::create_directories(dir);
  std::vector<std::string> paths;
  for (const auto& cam : cameras) {
    const std::string path = RigCalibrationPath(dir, cam);
    WriteCalibration(path, cam.name, CameraModel::FromConfig(cam));
    paths.push_back(path);
  }
  return paths;
}

std::vector<CameraModel> ReadRigCalibrations(const std::string& dir, const std::vector<models::CameraConfig>& cameras) {
  std::vector<CameraModel> models;
  for (const auto& cam : cameras)
    models.push_back(dir.empty() ? CameraModel::FromConfig(cam) : ReadCalibration(RigCalibrationPath(dir, cam)));
  return models;
}

}  // namespace ttbot::perception
