#pragma once
// RANSAC fit of a plane n·x = d (‖n‖ = 1) to 3-D points with outliers (Fischler & Bolles 1981):
//
//   repeat N times:  draw 3 distinct points → the plane through them (skipped if collinear);
//                    count the points within inlier_distance; keep the largest set (ties: the
//                    smaller sum of squared distances)
//   N adapts to the best inlier ratio w so far: N = log(1 − p) / log(1 − w³)  (p = confidence),
//   clamped to [min_iterations, max_iterations].
//   Then least squares on the best set (centroid and the eigenvector of the smallest eigenvalue
//   of the scatter matrix, i.e. total least squares), the inliers re-selected with the refitted
//   plane and refitted once more.
//
// Deterministic given the Rng's state; allocation-free; at most kMaxPoints points.

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <array>
#include <cstdint>

#include "common/random.h"
#include "common/serialize.h"

namespace ttbot::perception {

struct PlaneRansacConfig {
  double inlier_distance = 0.003;  ///< [m]
  double confidence = 0.999;       ///< probability of drawing one all-inlier sample
  int min_iterations = 20;
  int max_iterations = 400;
  int min_inliers = 6;

  template <class A> void Serialize(A* a) {
    using common::Limits;
    a->Visit("inlier_distance", &inlier_distance, "point-plane distance of an inlier [m]", Limits::Range(1e-5, 1.0));
    a->Visit("confidence", &confidence, "probability of one all-inlier sample, sets the iteration count", Limits::Range(0.5, 0.999999));
    a->Visit("min_iterations", &min_iterations, "fewest hypotheses", Limits::Range(1, 100000));
    a->Visit("max_iterations", &max_iterations, "most hypotheses", Limits::Range(1, 100000));
    a->Visit("min_inliers", &min_inliers, "fewest inliers of an accepted plane", Limits::Range(3, 100000));
  }
  /// Throws std::invalid_argument naming the field out of range.
  void Check() const;
};

struct PlaneFit {
  bool ok = false;
  Eigen::Vector3d normal = Eigen::Vector3d::UnitZ();    ///< unit; sign arbitrary
  double offset = 0.0;                                   ///< d of n·x = d [m]
  Eigen::Vector3d centroid = Eigen::Vector3d::Zero();   ///< of the inliers [m]
  int inliers = 0;
  int iterations = 0;  ///< hypotheses drawn
  double rms = 0.0;    ///< point-plane distance over the inliers [m]
};

class PlaneRansac {
 public:
  static constexpr int kMaxPoints = 1024;

  explicit PlaneRansac(const PlaneRansacConfig& config = {});

  /// Fits `n` points (n ≤ kMaxPoints; more are ignored). False (out->ok = false) with fewer
  /// than min_inliers consistent points.
  bool Fit(const Eigen::Vector3d* points, int n, common::Rng* rng, PlaneFit* out);

  /// Whether point k was an inlier of the last accepted fit.
  bool inlier(int k) const { return inlier_[k] != 0; }
  const PlaneRansacConfig& config() const { return config_; }

 private:
  // Marks the points within the threshold of (normal, offset) in `mask`; returns the count and
  // the sum of squared distances.
  int Score(const Eigen::Vector3d* points, int n, const Eigen::Vector3d& normal, double offset,
            std::array<uint8_t, kMaxPoints>* mask, double* sum_sq) const;
  // Total least squares plane of the masked points; false if degenerate.
  static bool LeastSquares(const Eigen::Vector3d* points, int n, const std::array<uint8_t, kMaxPoints>& mask,
                           Eigen::Vector3d* normal, double* offset, Eigen::Vector3d* centroid);

  PlaneRansacConfig config_;
  std::array<uint8_t, kMaxPoints> inlier_ = {};
  std::array<uint8_t, kMaxPoints> scratch_ = {};
};

}  // namespace ttbot::perception
