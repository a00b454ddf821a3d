#pragma once
// A calibrated camera: OpenCV's pinhole model with Brown–Conrady distortion (k1, k2, p1, p2, k3),
// so calibrations in OpenCV's FileStorage format map onto it one to one.
//
// Frames: world (see docs/architecture.md) → camera by X_c = R X_w + t; camera frame as OpenCV's:
// x right, y down, z along the optical axis. Normalised coordinates x = X_c/Z_c, y = Y_c/Z_c;
// distorted (r² = x² + y²):
//   x_d = x (1 + k1 r² + k2 r⁴ + k3 r⁶) + 2 p1 x y + p2 (r² + 2 x²)
//   y_d = y (1 + k1 r² + k2 r⁴ + k3 r⁶) + p1 (r² + 2 y²) + 2 p2 x y
//   u = fx x_d + cx,  v = fy y_d + cy.
// Undistort inverts this by fixed-point iteration (OpenCV's cvUndistortPoints scheme), to
// 1e-12 in normalised coordinates for the distortions of real lenses.

#include <Eigen/Core>
#include <array>

#include "models/camera_config.h"

namespace ttbot::perception {

struct CameraModel {
  double fx = 500, fy = 500, cx = 320, cy = 240;
  std::array<double, 5> distortion = {0, 0, 0, 0, 0};  ///< k1, k2, p1, p2, k3
  int width = 640, height = 480;
  Eigen::Matrix3d R = Eigen::Matrix3d::Identity();  ///< world → camera rotation
  Eigen::Vector3d t = Eigen::Vector3d::Zero();      ///< world → camera translation [m]

  /// A camera at config.position looking at config.target with world z "up" (image y down),
  /// square pixels from the vertical field of view, principal point at the image centre.
  static CameraModel FromConfig(const models::CameraConfig& config,
                                const std::array<double, 5>& distortion = {0, 0, 0, 0, 0});

  /// Optical centre in the world [m].
  Eigen::Vector3d Center() const { return -R.transpose() * t; }
  /// Pixel of a world point; false if it lies behind the camera (z_c ≤ 1e-6).
  bool Project(const Eigen::Vector3d& world, Eigen::Vector2d* pixel) const;
  /// Distortion of normalised coordinates (the model above, without fx, fy, cx, cy).
  Eigen::Vector2d Distort(const Eigen::Vector2d& normalised) const;
  /// Normalised, undistorted coordinates of a pixel.
  Eigen::Vector2d Undistort(const Eigen::Vector2d& pixel) const;
  /// Inside the image with a margin [pixel].
  bool InImage(const Eigen::Vector2d& pixel, double margin = 0.0) const {
    return pixel.x() >= margin && pixel.y() >= margin && pixel.x() <= width - 1 - margin &&
           pixel.y() <= height - 1 - margin;
  }
};

}  // namespace ttbot::perception
