#pragma once
// A 3-D point from its pixels in two or more calibrated cameras (the perception issue, item 3).
//
//   1. Undistort every pixel to normalised coordinates (x, y) of its camera.
//   2. Linear solution (DLT, Hartley & Zisserman §12.2): each view gives two rows
//        x (r3·X + t3) − (r1·X + t1) = 0,   y (r3·X + t3) − (r2·X + t2) = 0
//      of A [X; 1] = 0 with R = [r1; r2; r3], solved in the least-squares sense for X (the
//      inhomogeneous form, which is well posed for points in front of the cameras).
//   3. Non-linear refinement: Gauss–Newton on the reprojection error in pixels, through the full
//      distortion model, with a numerical 2×3 Jacobian per view (a few iterations).
//   4. Gating: if a view's reprojection error exceeds max_reprojection_px, the largest set of
//      views within the gate of the point of some pair of views is taken (a small RANSAC over all
//      pairs, most views first, then the smallest RMS) and the point re-solved on it. (A wrong
//      view that happens to lie on the epipolar line of a good one cannot be told apart.)
// Allocation-free; fixed capacity kMaxViews.

#include <Eigen/Core>
#include <array>

#include "common/serialize.h"
#include "perception/camera_model.h"

namespace ttbot::perception {

struct TriangulationConfig {
  double max_reprojection_px = 2.0;  ///< gate per view [pixel]
  int min_views = 2;
  int refine_iterations = 5;

  template <class A> void Serialize(A* a) {
    using common::Limits;
    a->Visit("max_reprojection_px", &max_reprojection_px, "reprojection gate per view [pixel]", Limits::Range(0.01, 100));
    a->Visit("min_views", &min_views, "fewest consistent views for a 3D point", Limits::Range(2, 8));
    a->Visit("refine_iterations", &refine_iterations, "Gauss-Newton steps on the reprojection error", Limits::Range(0, 50));
  }
};

struct Observation {
  int camera = 0;                                   ///< index into the triangulator's cameras
  Eigen::Vector2d pixel = Eigen::Vector2d::Zero();  ///< sub-pixel centre [pixel]
};

struct TriangulationResult {
  static constexpr int kMaxViews = 8;
  bool ok = false;
  Eigen::Vector3d point = Eigen::Vector3d::Zero();  ///< world [m]
  double rms_reprojection_px = 0.0;                 ///< over the views kept
  int views = 0;                                    ///< views kept
  std::array<bool, kMaxViews> inlier = {};          ///< per input observation
};

class Triangulator {
 public:
  static constexpr int kMaxCameras = 8;

  /// `cameras` (at most kMaxCameras) are copied. Throws std::invalid_argument otherwise.
  Triangulator(const CameraModel* cameras, int n_cameras, const TriangulationConfig& config = {});

  /// Triangulates `n` observations (n ≤ kMaxViews, each of a different camera).
  bool Solve(const Observation* obs, int n, TriangulationResult* out) const;

  const CameraModel& camera(int i) const { return cameras_[i]; }
  int n_cameras() const { return n_; }

 private:
  bool Linear(const Observation* obs, const std::array<bool, TriangulationResult::kMaxViews>& use, int n,
              Eigen::Vector3d* X) const;
  void Refine(const Observation* obs, const std::array<bool, TriangulationResult::kMaxViews>& use, int n,
              Eigen::Vector3d* X) const;
  bool Errors(const Observation* obs, const std::array<bool, TriangulationResult::kMaxViews>& use, int n,
              const Eigen::Vector3d& X, double* max_err, double* rms) const;

  std::array<CameraModel, kMaxCameras> cameras_;
  int n_ = 0;
  TriangulationConfig config_;
};

}  // namespace ttbot::perception
