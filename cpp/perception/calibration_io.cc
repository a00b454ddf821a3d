#include "perception/calibration_io.h"

#include <Eigen/LU>  // determinant
#include <opencv2/core.hpp>
#include <opencv2/core/persistence.hpp>

#include <filesystem>
#include <stdexcept>

#include "common/atomic_file.h"

namespace ttbot::perception {
namespace {

[[noreturn]] void Fail(const std::string& path, const std::string& key, const std::string& what) {
  throw std::runtime_error(path + ": " + key + ": " + what);
}

cv::Mat ReadMatrix(const cv::FileStorage& fs, const std::string& path, const char* key, int rows, int cols) {
  const cv::FileNode node = fs[key];
  if (node.empty()) Fail(path, key, "missing");
  auto wrong_size = [&](const std::string& got) {
    Fail(path, key, "expected " + std::to_string(rows) + "x" + std::to_string(cols) + " values, got " + got);
  };
  // The declared size before reading: OpenCV allocates rows x cols first, whatever the data holds.
  if (node.isMap()) {
    const cv::FileNode r = node["rows"], k = node["cols"];
    if (!r.isInt() || !k.isInt()) wrong_size("no integer rows and cols");
    if (static_cast<long long>(static_cast<int>(r)) * static_cast<int>(k) != static_cast<long long>(rows) * cols)
      wrong_size(std::to_string(static_cast<int>(r)) + "x" + std::to_string(static_cast<int>(k)));
  }
  cv::Mat m;
  try {
    node >> m;
  } catch (const cv::Exception& e) {
    Fail(path, key, std::string("not a matrix (") + e.what() + ")");
  }
  if (m.total() != static_cast<std::size_t>(rows * cols)) wrong_size(std::to_string(m.rows) + "x" + std::to_string(m.cols));
  m.convertTo(m, CV_64F);
  m = m.reshape(1, rows);
  for (int r = 0; r < rows; ++r)
    for (int c = 0; c < cols; ++c)
      if (!std::isfinite(m.at<double>(r, c))) Fail(path, key, "not finite");
  return m;
}

int ReadInt(const cv::FileStorage& fs, const std::string& path, const char* key) {
  const cv::FileNode node = fs[key];
  if (node.empty() || !node.isInt()) Fail(path, key, "missing or not an integer");
  return static_cast<int>(node);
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

// `source`: a file name, or a whole file's text with FileStorage::MEMORY in `flags`; `path`
// names it in errors.
void OpenStorage(const std::string& source, int flags, const std::string& path, cv::FileStorage* fs) {
  try {
    fs->open(source, cv::FileStorage::READ | cv::FileStorage::FORMAT_AUTO | flags);
  } catch (const std::exception& e) {  // cv::Exception, and std::length_error from OpenCV 4.6's parser
    throw std::runtime_error(path + ": not an OpenCV FileStorage file (" + e.what() + ")");
  }
  if (!fs->isOpened()) throw std::runtime_error(path + ": cannot be read as an OpenCV FileStorage file");
}

CameraModel ReadFields(const cv::FileStorage& fs, const std::string& path, std::string* camera_name) {
  // FileStorage's lookup of a key asserts (throws cv::Exception) on anything but a mapping.
  if (!fs.root().isMap()) throw std::runtime_error(path + ": not a mapping of calibration keys");
  CameraModel c;
  if (camera_name) {
    const cv::FileNode n = fs["camera_name"];
    *camera_name = n.isString() ? static_cast<std::string>(n) : std::string();
  }
  c.width = ReadInt(fs, path, "image_width");
  c.height = ReadInt(fs, path, "image_height");
  if (c.width <= 0 || c.height <= 0) Fail(path, "image_width", "image size must be positive");
  const cv::Mat K = ReadMatrix(fs, path, "camera_matrix", 3, 3);
  c.fx = K.at<double>(0, 0);
  c.fy = K.at<double>(1, 1);
  c.cx = K.at<double>(0, 2);
  c.cy = K.at<double>(1, 2);
  if (!(c.fx > 0 && c.fy > 0)) Fail(path, "camera_matrix", "focal lengths must be positive");
  const cv::Mat D = ReadMatrix(fs, path, "distortion_coefficients", 1, 5);
  for (int i = 0; i < 5; ++i) c.distortion[i] = D.at<double>(0, i);
  const cv::Mat R = ReadMatrix(fs, path, "rotation_matrix", 3, 3);
  const cv::Mat t = ReadMatrix(fs, path, "translation_vector", 3, 1);
  for (int r = 0; r < 3; ++r) {
    c.t[r] = t.at<double>(r, 0);
    for (int k = 0; k < 3; ++k) c.R(r, k) = R.at<double>(r, k);
  }
  if ((c.R * c.R.transpose() - Eigen::Matrix3d::Identity()).norm() > 1e-6 || c.R.determinant() < 0)
    Fail(path, "rotation_matrix", "not a rotation");
  return c;
}

CameraModel ReadFrom(const cv::FileStorage& fs, const std::string& path, std::string* camera_name) {
  try {
    return ReadFields(fs, path, camera_name);
  } catch (const cv::Exception& e) {
    // A key missing from the first document is looked up in every later one, and a later one
    // that is not a mapping asserts; any other of OpenCV's errors is the file's error too.
    throw std::runtime_error(path + ": not a calibration file (" + e.what() + ")");
  }
}

}  // namespace

CameraModel ReadCalibration(const std::string& path, std::string* camera_name) {
  if (!std::filesystem::is_regular_file(path)) throw std::runtime_error(path + ": no such calibration file");
  cv::FileStorage fs;
  OpenStorage(path, 0, path, &fs);
  return ReadFrom(fs, path, camera_name);
}

CameraModel ParseCalibration(const std::string& text, const std::string& source, std::string* camera_name) {
  cv::FileStorage fs;
  OpenStorage(text, cv::FileStorage::MEMORY, source, &fs);
  return ReadFrom(fs, source, camera_name);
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
