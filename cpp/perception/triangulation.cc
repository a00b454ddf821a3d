#include "perception/triangulation.h"

#include <Eigen/Dense>
#include <cmath>
#include <stdexcept>

namespace ttbot::perception {

Triangulator::Triangulator(const CameraModel* cameras, int n_cameras, const TriangulationConfig& config)
    : n_(n_cameras), config_(config) {
  if (n_cameras < 2 || n_cameras > kMaxCameras)
    throw std::invalid_argument("Triangulator: needs 2.." + std::to_string(kMaxCameras) + " cameras");
  for (int i = 0; i < n_cameras; ++i) cameras_[i] = cameras[i];
}

bool Triangulator::Linear(const Observation* obs, const std::array<bool, TriangulationResult::kMaxViews>& use, int n,
                          Eigen::Vector3d* X) const {
  Eigen::Matrix3d AtA = Eigen::Matrix3d::Zero();
  Eigen::Vector3d Atb = Eigen::Vector3d::Zero();
  int rows = 0;
  for (int k = 0; k < n; ++k) {
    if (!use[k]) continue;
    const CameraModel& c = cameras_[obs[k].camera];
    const Eigen::Vector2d m = c.Undistort(obs[k].pixel);
    for (int j = 0; j < 2; ++j) {
      // (m_j r3 − r_j) · X = t_j − m_j t3
      const Eigen::Vector3d a = m[j] * c.R.row(2).transpose() - c.R.row(j).transpose();
      const double b = c.t[j] - m[j] * c.t[2];
      AtA += a * a.transpose();
      Atb += a * b;
      ++rows;
    }
  }
  if (rows < 4) return false;
  Eigen::LDLT<Eigen::Matrix3d> ldlt(AtA);
  if (ldlt.info() != Eigen::Success) return false;
  *X = ldlt.solve(Atb);
  return X->allFinite();
}

void Triangulator::Refine(const Observation* obs, const std::array<bool, TriangulationResult::kMaxViews>& use, int n,
                          Eigen::Vector3d* X) const {
  constexpr double kH = 1e-6;  // [m] numerical Jacobian step
  for (int it = 0; it < config_.refine_iterations; ++it) {
    Eigen::Matrix3d JtJ = Eigen::Matrix3d::Zero();
    Eigen::Vector3d Jtr = Eigen::Vector3d::Zero();
    for (int k = 0; k < n; ++k) {
      if (!use[k]) continue;
      const CameraModel& c = cameras_[obs[k].camera];
      Eigen::Vector2d p;
      if (!c.Project(*X, &p)) return;
      const Eigen::Vector2d r = p - obs[k].pixel;
      Eigen::Matrix<double, 2, 3> J;
      for (int d = 0; d < 3; ++d) {
        Eigen::Vector3d Xd = *X;
        Xd[d] += kH;
        Eigen::Vector2d pd;
        if (!c.Project(Xd, &pd)) return;
        J.col(d) = (pd - p) / kH;
      }
      JtJ += J.transpose() * J;
      Jtr += J.transpose() * r;
    }
    const Eigen::Vector3d step = JtJ.ldlt().solve(-Jtr);
    if (!step.allFinite()) return;
    *X += step;
    if (step.norm() < 1e-12) return;
  }
}

// Max and RMS reprojection error of X over the used views; false if X is behind a camera.
bool Triangulator::Errors(const Observation* obs, const std::array<bool, TriangulationResult::kMaxViews>& use, int n,
                          const Eigen::Vector3d& X, double* max_err, double* rms) const {
  double sum2 = 0, worst = 0;
  int views = 0;
  for (int k = 0; k < n; ++k) {
    if (!use[k]) continue;
    Eigen::Vector2d p;
    if (!cameras_[obs[k].camera].Project(X, &p)) return false;
    const double e = (p - obs[k].pixel).norm();
    sum2 += e * e;
    worst = std::max(worst, e);
    ++views;
  }
  *max_err = worst;
  *rms = views ? std::sqrt(sum2 / views) : 0.0;
  return views > 0;
}

bool Triangulator::Solve(const Observation* obs, int n, TriangulationResult* out) const {
  *out = TriangulationResult{};
  if (n > TriangulationResult::kMaxViews) n = TriangulationResult::kMaxViews;
  std::array<bool, TriangulationResult::kMaxViews> valid = {};
  int n_valid = 0;
  for (int k = 0; k < n; ++k) {
    valid[k] = obs[k].camera >= 0 && obs[k].camera < n_;
    n_valid += valid[k];
  }
  if (n_valid < config_.min_views) return false;
  auto finish = [&](const std::array<bool, TriangulationResult::kMaxViews>& use, const Eigen::Vector3d& X) {
    double worst = 0, rms = 0;
    if (!Errors(obs, use, n, X, &worst, &rms) || worst > config_.max_reprojection_px) return false;
    out->ok = true;
    out->point = X;
    out->rms_reprojection_px = rms;
    out->inlier = use;
    out->views = 0;
    for (int k = 0; k < n; ++k) out->views += use[k];
    return out->views >= config_.min_views;
  };
  // Every view agrees: done.
  Eigen::Vector3d X;
  if (Linear(obs, valid, n, &X)) {
    Refine(obs, valid, n, &X);
    if (finish(valid, X)) return true;
  }
  // Otherwise the largest set of views consistent with the point of some pair (fewest views,
  // so at most 28 pairs), then refined on that set.
  std::array<bool, TriangulationResult::kMaxViews> best = {};
  int best_count = 0;
  double best_rms = 0;
  for (int a = 0; a < n; ++a)
    for (int b = a + 1; b < n; ++b) {
      if (!valid[a] || !valid[b]) continue;
      std::array<bool, TriangulationResult::kMaxViews> pair = {};
      pair[a] = pair[b] = true;
      Eigen::Vector3d P;
      if (!Linear(obs, pair, n, &P)) continue;
      Refine(obs, pair, n, &P);
      std::array<bool, TriangulationResult::kMaxViews> consensus = {};
      int count = 0;
      double sum2 = 0;
      for (int k = 0; k < n; ++k) {
        if (!valid[k]) continue;
        Eigen::Vector2d p;
        if (!cameras_[obs[k].camera].Project(P, &p)) continue;
        const double e = (p - obs[k].pixel).norm();
        if (e <= config_.max_reprojection_px) consensus[k] = true, ++count, sum2 += e * e;
      }
      const double rms = count ? std::sqrt(sum2 / count) : 0.0;
      if (count > best_count || (count == best_count && count > 0 && rms < best_rms))
        best = consensus, best_count = count, best_rms = rms;
    }
  if (best_count < config_.min_views) return false;
  if (!Linear(obs, best, n, &X)) return false;
  Refine(obs, best, n, &X);
  return finish(best, X);
}

}  // namespace ttbot::perception
