#pragma once
// Camera calibrations in OpenCV's FileStorage YAML, one file per camera (the perception issue,
// item 1), so calibrations from OpenCV's tools (cv::calibrateCamera + an extrinsic solve) load
// as they are:
//
//   %YAML:1.0
//   ---
//   camera_name: ball_cam_0
//   image_width: 640
//   image_height: 480
//   camera_matrix: !!opencv-matrix          # [fx 0 cx; 0 fy cy; 0 0 1]
//   distortion_coefficients: !!opencv-matrix  # 1×5: k1 k2 p1 p2 k3
//   rotation_matrix: !!opencv-matrix        # 3×3, world → camera (X_c = R X_w + t)
//   translation_vector: !!opencv-matrix     # 3×1 [m]
//
// Camera axes are OpenCV's (x right, y down, z along the optical axis); the world frame is the
// project's (docs/architecture.md). Errors name the file and the key (std::runtime_error).
// OpenCV writes the files; yaml-cpp reads them (OpenCV 4.6's parser hangs on some malformed files).

#include <string>
#include <vector>

#include "perception/camera_model.h"

namespace ttbot::perception {

void WriteCalibration(const std::string& path, const std::string& camera_name, const CameraModel& camera);

/// Reads one calibration; `camera_name` receives the file's name (may be null).
CameraModel ReadCalibration(const std::string& path, std::string* camera_name = nullptr);
/// The same from the file's text (errors name `source` in place of the path).
CameraModel ParseCalibration(const std::string& text, const std::string& source, std::string* camera_name = nullptr);

/// `dir`/<name>.yaml for each camera of the rig's list, from the rig's geometry (no distortion):
/// the calibrations of the simulated cameras. Returns the paths written.
std::vector<std::string> WriteRigCalibrations(const std::string& dir, const std::vector<models::CameraConfig>& cameras);

/// The calibrations `dir`/<name>.yaml of the rig's cameras, in the rig's order; `dir` "" gives
/// the rig's exact geometry instead. Errors name the file and the key.
std::vector<CameraModel> ReadRigCalibrations(const std::string& dir, const std::vector<models::CameraConfig>& cameras);

}  // namespace ttbot::perception
