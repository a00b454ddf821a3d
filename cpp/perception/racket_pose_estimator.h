#pragma once
// The opponent racket's 3-D pose from the racket pixels of the opponent cameras, one 60 Hz frame
// set at a time (the anticipation paper, Wang et al. IROS 2011, §III-A, after the CRF tracker):
//
//   1. Summarise each valid view (RacketStereo::Summarize): pixel count, centroid, row extremes.
//   2. A rough centre: the views' mask centroids triangulated (Triangulator, loose gate); a view
//      whose centroid disagrees with the others is dropped (its tracker is on something else).
//   3. Good views: the mask area against a facing disc's at the rough distance,
//      A / (π (r f / D)²) ≈ |cos(normal, viewing ray)|, within [min_area_ratio, max_area_ratio]
//      (a camera seeing the blade edge-on has a thin line of pixels whose extremes say little).
//   4. Every pair of good views: rim points (RacketStereo::Match).
//   5. RANSAC plane (PlaneRansac). If the plane shows a used camera at less than
//      min_view_angle_deg from edge-on, that camera's pairs are removed and the plane refitted.
//   6. Centre: a circle of the blade radius fitted to the inliers in the plane — Kåsa's algebraic
//      fit (1976) to start, then Gauss–Newton on the geometric residual |q − c| − r with r fixed,
//      which stays well posed on a partly missing rim; points off the circle by more than
//      circle_inlier_distance are dropped once and the fit repeated.
//   7. Normal oriented as sim::RacketState::normal of the opponent: towards the robot (−x),
//      see sim::AimResult::normal. A flat blade's two faces look alike to the cameras.
//   8. Velocity of the centre from a constant-velocity Kalman filter over frames.
//   9. Per view: whether its mask centroid lies near the estimate's projected centre, for the
//      tracker to repair a view whose window went wrong (ReprojectCenter, ViewAgreed).
//
// Allocation-free after construction; deterministic for a seed (RANSAC draws).

#include <Eigen/Core>
#include <array>
#include <cstdint>
#include <memory>

#include "common/random.h"
#include "common/serialize.h"
#include "perception/camera_model.h"
#include "perception/constant_velocity_filter.h"
#include "perception/plane_ransac.h"
#include "perception/racket_stereo.h"
#include "perception/racket_view.h"
#include "perception/triangulation.h"

namespace ttbot::perception {

struct RacketPoseConfig {
  double blade_radius = 0.076;         ///< models::RacketGeometry::radius [m]
  int min_pixels = 30;                 ///< fewest racket pixels of a usable view
  double min_area_ratio = 0.12;        ///< mask area / facing-disc area of a good view
  double max_area_ratio = 2.5;         ///< more than this is not the racket alone
  double centroid_gate_px = 8.0;       ///< reprojection gate of the centroid triangulation [pixel]
  double min_view_angle_deg = 6.0;     ///< a used camera's viewing ray against the fitted plane [deg]
  int min_points = 12;                 ///< fewest rim points for a plane
  double circle_inlier_distance = 0.012;  ///< rim point off the fitted circle beyond which it is dropped [m]
  double agree_radius_fraction = 0.6;  ///< view agrees if its centroid is within this × blade radius [pixel/pixel]
  RacketStereoConfig stereo;
  PlaneRansacConfig plane{0.015, 0.999, 20, 300, 8};
  ConstantVelocityFilterConfig velocity;

  template <class A> void Serialize(A* a) {
    using common::Limits;
    a->Visit("blade_radius", &blade_radius, "radius of the blade disc [m]", Limits::Range(0.03, 0.2));
    a->Visit("min_pixels", &min_pixels, "fewest racket pixels of a usable view", Limits::Range(3, 1000000));
    a->Visit("min_area_ratio", &min_area_ratio, "mask area over a facing disc's for a good (not edge-on) view", Limits::Range(0, 1));
    a->Visit("max_area_ratio", &max_area_ratio, "mask area over a facing disc's beyond which a view is not the racket alone", Limits::Range(1, 100));
    a->Visit("centroid_gate_px", &centroid_gate_px, "reprojection gate of the mask-centroid triangulation [pixel]", Limits::Range(0.1, 200));
    a->Visit("min_view_angle_deg", &min_view_angle_deg, "least angle between a used camera's ray and the fitted plane [deg]", Limits::Range(0, 60));
    a->Visit("min_points", &min_points, "fewest rim points for a plane fit", Limits::Range(3, 1000));
    a->Visit("circle_inlier_distance", &circle_inlier_distance, "rim point distance from the fitted circle beyond which it is dropped [m]", Limits::Range(1e-4, 0.2));
    a->Visit("agree_radius_fraction", &agree_radius_fraction, "a view agrees if its centroid is within this fraction of the blade's image radius", Limits::Range(0.01, 10));
    a->Visit("stereo", &stereo, "epipolar matching of the rim extremes");
    a->Visit("plane", &plane, "RANSAC plane fit of the rim points");
    a->Visit("velocity", &velocity, "constant-velocity filter of the centre");
  }
  /// Throws std::invalid_argument naming the field out of range (nested configs included).
  void Check() const;
};

struct RacketPoseEstimate {
  bool ok = false;
  double t = 0;                                          ///< frame time [s]
  Eigen::Vector3d center = Eigen::Vector3d::Zero();      ///< blade centre, world [m]
  Eigen::Vector3d normal = -Eigen::Vector3d::UnitX();    ///< unit, towards the robot
  Eigen::Vector3d velocity = Eigen::Vector3d::Zero();    ///< of the centre [m/s]
  double confidence = 0;  ///< inlier fraction × angular coverage of the rim, in [0, 1]
  int camera_mask = 0;    ///< bit c set: camera c's pairs gave the points
  int points = 0;         ///< rim points triangulated
  int inliers = 0;        ///< of the plane and the circle
};

class RacketPoseEstimator {
 public:
  static constexpr int kMaxCameras = RacketStereo::kMaxCameras;
  static constexpr int kMaxPoints = PlaneRansac::kMaxPoints;

  /// `cameras` are copied. Throws std::invalid_argument for a bad count or config.
  RacketPoseEstimator(const CameraModel* cameras, int n_cameras, const RacketPoseConfig& config, uint64_t seed);
  ~RacketPoseEstimator();

  /// One frame set at time t (`n` views, each of a different camera). False (out->ok = false)
  /// when fewer than two good views or too few consistent rim points remain. Throws
  /// std::invalid_argument for a view that breaks RacketView's contract.
  bool Estimate(double t, const RacketView* views, int n, RacketPoseEstimate* out);

  /// The last estimate's centre (or, after a failed frame, the filter's prediction for it)
  /// projected into camera i; false if there is none or it lies behind the camera.
  bool ReprojectCenter(int camera, Eigen::Vector2d* pixel) const;
  /// Whether camera i's view of the last frame set was valid and its racket pixels centred on
  /// the estimate (within agree_radius_fraction of the blade's image radius).
  bool ViewAgreed(int camera) const;

  /// Rim points of the last frame set and whether each was an inlier (for tests and plots).
  int n_points() const { return n_points_; }
  const Eigen::Vector3d& point(int k) const;
  bool point_inlier(int k) const { return ransac_.inlier(k); }
  const RacketPoseConfig& config() const { return config_; }

 private:
  struct Scratch;
  bool Fit(double t, const RacketView* views, int n, RacketPoseEstimate* out);
  // Blade radius in camera c's image at the distance of `center` [pixel].
  double ImageRadius(int camera, const Eigen::Vector3d& center) const;

  std::array<CameraModel, kMaxCameras> cameras_;
  int n_ = 0;
  RacketPoseConfig config_;
  RacketStereo stereo_;
  Triangulator centroids_;
  PlaneRansac ransac_;
  ConstantVelocityFilter filter_;
  common::Rng rng_;
  std::unique_ptr<Scratch> scratch_;  // summaries and points, allocated once
  int n_points_ = 0;
  std::array<bool, kMaxCameras> agreed_ = {};
  bool has_center_ = false;
  Eigen::Vector3d center_ = Eigen::Vector3d::Zero();
};

}  // namespace ttbot::perception
