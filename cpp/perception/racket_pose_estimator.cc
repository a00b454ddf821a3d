#include "perception/racket_pose_estimator.h"

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

namespace ttbot::perception {

struct RacketPoseEstimator::Scratch {
  std::array<MaskSummary, kMaxCameras> summaries;
  std::array<Eigen::Vector3d, kMaxPoints> points;
  std::array<int, kMaxPoints> pair_cameras;      // bit mask of the two cameras that gave point k
  std::array<Eigen::Vector2d, kMaxPoints> plane;  // inliers in the plane's coordinates
};

namespace {

constexpr double kDeg = M_PI / 180.0;

// Centre of a circle of known radius r through 2-D points: Kåsa's algebraic fit
// x² + y² + D x + E y + F = 0 (linear least squares) for the start, then Gauss–Newton on the
// geometric residuals |q_k − c| − r. Points beyond `trim` of the circle are dropped once and the
// fit repeated. Returns false for fewer than 3 points or a singular system.
bool FitCircleOfRadius(const Eigen::Vector2d* q, int n, double r, double trim, Eigen::Vector2d* center, int* used) {
  if (n < 3) return false;
  Eigen::Matrix3d AtA = Eigen::Matrix3d::Zero();
  Eigen::Vector3d Atb = Eigen::Vector3d::Zero();
  for (int k = 0; k < n; ++k) {
    const Eigen::Vector3d a(q[k].x(), q[k].y(), 1.0);
    AtA += a * a.transpose();
    Atb -= a * q[k].squaredNorm();
  }
  const Eigen::Vector3d def = AtA.ldlt().solve(Atb);
  if (!def.allFinite()) return false;
  Eigen::Vector2d c(-0.5 * def[0], -0.5 * def[1]);
  double limit = 1e300;  // first pass: every point
  for (int pass = 0; pass < 2; ++pass) {
    int m = 0;
    for (int it = 0; it < 10; ++it) {
      Eigen::Matrix2d JtJ = Eigen::Matrix2d::Zero();
      Eigen::Vector2d Jtr = Eigen::Vector2d::Zero();
      m = 0;
      for (int k = 0; k < n; ++k) {
        const Eigen::Vector2d d = q[k] - c;
        const double dist = d.norm();
        if (dist < 1e-9 || std::abs(dist - r) > limit) continue;
        const Eigen::Vector2d J = -d / dist;  // ∂(|q − c| − r)/∂c
        JtJ += J * J.transpose();
        Jtr += J * (dist - r);
        ++m;
      }
      if (m < 3) return false;
      const Eigen::Vector2d step = JtJ.ldlt().solve(-Jtr);
      if (!step.allFinite()) return false;
      c += step;
      if (step.norm() < 1e-9) break;
    }
    *used = m;
    limit = trim;
  }
  *center = c;
  return true;
}

}  // namespace

void RacketPoseConfig::Check() const {
  auto fail = [](const char* field, const std::string& why) {
    throw std::invalid_argument(std::string("RacketPoseConfig.") + field + ": " + why);
  };
  if (!(blade_radius > 0)) fail("blade_radius", "must be > 0");
  if (min_pixels < 1) fail("min_pixels", "must be >= 1");
  if (!(min_area_ratio >= 0 && min_area_ratio < max_area_ratio)) fail("min_area_ratio", "must lie in [0, max_area_ratio)");
  if (!(centroid_gate_px > 0)) fail("centroid_gate_px", "must be > 0");
  if (!(min_view_angle_deg >= 0 && min_view_angle_deg < 90)) fail("min_view_angle_deg", "must lie in [0, 90)");
  if (min_points < 3) fail("min_points", "must be >= 3");
  if (!(circle_inlier_distance > 0)) fail("circle_inlier_distance", "must be > 0");
  if (!(agree_radius_fraction > 0)) fail("agree_radius_fraction", "must be > 0");
  stereo.Check();
  plane.Check();
  velocity.Check();
}

RacketPoseEstimator::RacketPoseEstimator(const CameraModel* cameras, int n_cameras, const RacketPoseConfig& config,
                                         uint64_t seed)
    : n_(n_cameras),
      config_((config.Check(), config)),
      stereo_(cameras, n_cameras, config.stereo),
      centroids_(cameras, n_cameras, TriangulationConfig{config.centroid_gate_px, 2, 3}),
      ransac_(config.plane),
      filter_(config.velocity),
      rng_(seed),
      scratch_(std::make_unique<Scratch>()) {
  if (n_cameras < 2 || n_cameras > kMaxCameras)
    throw std::invalid_argument("RacketPoseEstimator: n_cameras must be 2.." + std::to_string(kMaxCameras));
  for (int i = 0; i < n_cameras; ++i) cameras_[i] = cameras[i];
}

RacketPoseEstimator::~RacketPoseEstimator() = default;

const Eigen::Vector3d& RacketPoseEstimator::point(int k) const { return scratch_->points[k]; }

double RacketPoseEstimator::ImageRadius(int camera, const Eigen::Vector3d& center) const {
  const CameraModel& c = cameras_[camera];
  const double depth = (c.R * center + c.t).z();
  return depth > 1e-6 ? config_.blade_radius * std::sqrt(c.fx * c.fy) / depth : 0.0;
}

bool RacketPoseEstimator::Estimate(double t, const RacketView* views, int n, RacketPoseEstimate* out) {
  *out = RacketPoseEstimate{};
  out->t = t;
  agreed_.fill(false);
  n_points_ = 0;
  const bool ok = Fit(t, views, n, out);
  if (ok) {
    filter_.Update(t, out->center);
    out->velocity = filter_.velocity();
    center_ = out->center;
    has_center_ = true;
  } else {
    has_center_ = filter_.Predict(t, &center_);
  }
  // Agreement of every valid view with the estimate (or the prediction).
  if (has_center_)
    for (int k = 0; k < n; ++k) {
      const RacketView& v = views[k];
      if (!v.valid || v.camera < 0 || v.camera >= n_) continue;
      const MaskSummary& s = scratch_->summaries[v.camera];
      Eigen::Vector2d p;
      if (s.pixels < config_.min_pixels || !cameras_[v.camera].Project(center_, &p)) continue;
      agreed_[v.camera] = (s.centroid - p).norm() <= config_.agree_radius_fraction * ImageRadius(v.camera, center_);
    }
  return ok;
}

bool RacketPoseEstimator::Fit(double t, const RacketView* views, int n, RacketPoseEstimate* out) {
  Scratch& s = *scratch_;
  // 1. Summaries of the valid views with enough pixels.
  std::array<int, kMaxCameras> cand = {};  // index into views
  int n_cand = 0, seen = 0;
  for (int k = 0; k < n; ++k) {
    const RacketView& v = views[k];
    if (!v.valid) continue;
    if (v.camera < 0 || v.camera >= n_)
      throw std::invalid_argument("RacketView.camera: index " + std::to_string(v.camera) + " out of range");
    if (seen & (1 << v.camera)) throw std::invalid_argument("RacketView.camera: two views of one camera");
    seen |= 1 << v.camera;
    MaskSummary& sum = s.summaries[v.camera];
    stereo_.Summarize(v, &sum);
    if (sum.pixels >= config_.min_pixels) cand[n_cand++] = k;
  }
  if (n_cand < 2) return false;

  // 2. Rough centre from the mask centroids; views the gate rejects are dropped.
  std::array<Observation, kMaxCameras> obs;
  for (int k = 0; k < n_cand; ++k) obs[k] = {views[cand[k]].camera, s.summaries[views[cand[k]].camera].centroid};
  TriangulationResult rough;
  if (!centroids_.Solve(obs.data(), n_cand, &rough)) return false;

  // 3. Good views: not edge-on by the mask's area against a facing disc's.
  std::array<int, kMaxCameras> good = {};
  int n_good = 0;
  for (int k = 0; k < n_cand; ++k) {
    if (!rough.inlier[k]) continue;
    const int c = views[cand[k]].camera;
    const double rpx = ImageRadius(c, rough.point);
    if (rpx <= 0) continue;
    const double ratio = s.summaries[c].pixels / (M_PI * rpx * rpx);
    if (ratio >= config_.min_area_ratio && ratio <= config_.max_area_ratio) good[n_good++] = cand[k];
  }

  // 4.–5. Rim points of every good pair, RANSAC plane; a camera the plane shows edge-on is
  // removed and the plane refitted (at most once per camera).
  int excluded = 0;
  PlaneFit plane;
  for (int attempt = 0; attempt <= kMaxCameras; ++attempt) {
    int np = 0;
    for (int a = 0; a < n_good; ++a)
      for (int b = a + 1; b < n_good; ++b) {
        const RacketView &va = views[good[a]], &vb = views[good[b]];
        const int bits = (1 << va.camera) | (1 << vb.camera);
        if (bits & excluded) continue;
        const int m = stereo_.Match(va, s.summaries[va.camera], vb, s.summaries[vb.camera], &s.points[np],
                                    kMaxPoints - np);
        for (int k = np; k < np + m; ++k) s.pair_cameras[k] = bits;
        np += m;
      }
    n_points_ = np;
    out->points = np;
    if (np < config_.min_points || !ransac_.Fit(s.points.data(), np, &rng_, &plane)) return false;
    int used = 0;
    for (int k = 0; k < np; ++k) used |= s.pair_cameras[k];
    int worst = -1;
    double worst_sin = std::sin(config_.min_view_angle_deg * kDeg);
    for (int c = 0; c < n_; ++c) {
      if (!(used & (1 << c))) continue;
      const Eigen::Vector3d ray = (plane.centroid - cameras_[c].Center()).normalized();
      const double sin_angle = std::abs(plane.normal.dot(ray));
      if (sin_angle < worst_sin) worst = c, worst_sin = sin_angle;
    }
    out->camera_mask = used;
    if (worst < 0) break;
    excluded |= 1 << worst;
  }

  // 6. Centre: circle of the blade radius through the inliers, in the plane's coordinates.
  const Eigen::Vector3d nrm = plane.normal, u = nrm.unitOrthogonal(), w = nrm.cross(u);
  int m = 0;
  for (int k = 0; k < n_points_; ++k)
    if (ransac_.inlier(k)) {
      const Eigen::Vector3d d = s.points[k] - plane.centroid;
      s.plane[m++] = Eigen::Vector2d(d.dot(u), d.dot(w));
    }
  Eigen::Vector2d c2;
  int used = 0;
  if (!FitCircleOfRadius(s.plane.data(), m, config_.blade_radius, config_.circle_inlier_distance, &c2, &used))
    return false;
  if (used < config_.min_points) return false;
  out->center = plane.centroid + c2.x() * u + c2.y() * w;
  // 7. The opponent's convention: the normal faces the robot (−x).
  out->normal = nrm.x() > 0 ? Eigen::Vector3d(-nrm) : nrm;
  out->inliers = used;

  // Confidence: inlier fraction times the share of 16 sectors of the rim that hold a point.
  int sectors = 0;
  for (int k = 0; k < m; ++k) {
    const Eigen::Vector2d d = s.plane[k] - c2;
    if (std::abs(d.norm() - config_.blade_radius) > config_.circle_inlier_distance) continue;
    const int sector = std::min(15, static_cast<int>((std::atan2(d.y(), d.x()) + M_PI) / (2 * M_PI) * 16));
    sectors |= 1 << sector;
  }
  int covered = 0;
  for (int b = 0; b < 16; ++b) covered += (sectors >> b) & 1;
  out->confidence = static_cast<double>(used) / std::max(1, n_points_) * covered / 16.0;
  out->ok = true;
  return true;
}

bool RacketPoseEstimator::ReprojectCenter(int camera, Eigen::Vector2d* pixel) const {
  if (!has_center_ || camera < 0 || camera >= n_) return false;
  return cameras_[camera].Project(center_, pixel);
}

bool RacketPoseEstimator::ViewAgreed(int camera) const {
  return camera >= 0 && camera < n_ && agreed_[camera];
}

}  // namespace ttbot::perception
