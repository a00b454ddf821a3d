#include "perception/plane_ransac.h"

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

namespace ttbot::perception {

void PlaneRansacConfig::Check() const {
  auto fail = [](const char* field, const std::string& why) {
    throw std::invalid_argument(std::string("PlaneRansacConfig.") + field + ": " + why);
  };
  if (!(inlier_distance > 0)) fail("inlier_distance", "must be > 0");
  if (!(confidence > 0 && confidence < 1)) fail("confidence", "must lie in (0, 1)");
  if (min_iterations < 1) fail("min_iterations", "must be >= 1");
  if (max_iterations < min_iterations) fail("max_iterations", "must be >= min_iterations");
  if (min_inliers < 3) fail("min_inliers", "must be >= 3");
}

PlaneRansac::PlaneRansac(const PlaneRansacConfig& config) : config_(config) { config_.Check(); }

int PlaneRansac::Score(const Eigen::Vector3d* points, int n, const Eigen::Vector3d& normal, double offset,
                       std::array<uint8_t, kMaxPoints>* mask, double* sum_sq) const {
  const double tol = config_.inlier_distance;
  int count = 0;
  double s = 0;
  for (int k = 0; k < n; ++k) {
    const double e = normal.dot(points[k]) - offset;
    const bool in = std::abs(e) <= tol;
    (*mask)[k] = in;
    if (in) ++count, s += e * e;
  }
  *sum_sq = s;
  return count;
}

bool PlaneRansac::LeastSquares(const Eigen::Vector3d* points, int n, const std::array<uint8_t, kMaxPoints>& mask,
                               Eigen::Vector3d* normal, double* offset, Eigen::Vector3d* centroid) {
  Eigen::Vector3d c = Eigen::Vector3d::Zero();
  int m = 0;
  for (int k = 0; k < n; ++k)
    if (mask[k]) c += points[k], ++m;
  if (m < 3) return false;
  c /= m;
  Eigen::Matrix3d scatter = Eigen::Matrix3d::Zero();
  for (int k = 0; k < n; ++k)
    if (mask[k]) {
      const Eigen::Vector3d q = points[k] - c;
      scatter += q * q.transpose();
    }
  // The plane minimising the squared orthogonal distances passes through the centroid with the
  // normal of the smallest eigenvalue (eigenvalues ascending in Eigen's solver).
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig(scatter);
  if (eig.info() != Eigen::Success) return false;
  // Collinear points: two vanishing eigenvalues leave the normal undetermined.
  if (eig.eigenvalues()[1] <= 1e-12 * std::max(1e-300, eig.eigenvalues()[2])) return false;
  *normal = eig.eigenvectors().col(0).normalized();
  *offset = normal->dot(c);
  *centroid = c;
  return normal->allFinite();
}

bool PlaneRansac::Fit(const Eigen::Vector3d* points, int n, common::Rng* rng, PlaneFit* out) {
  *out = PlaneFit{};
  n = std::min(n, kMaxPoints);
  if (n < std::max(3, config_.min_inliers)) return false;

  int best_count = 0;
  double best_sum = 0;
  Eigen::Vector3d best_normal = Eigen::Vector3d::UnitZ();
  double best_offset = 0;
  int needed = config_.min_iterations, it = 0;
  const double log_fail = std::log(1.0 - config_.confidence);
  for (; it < needed && it < config_.max_iterations; ++it) {
    const int a = static_cast<int>(rng->Uniform01() * n);
    int b = static_cast<int>(rng->Uniform01() * (n - 1));
    b += b >= a;
    int c = static_cast<int>(rng->Uniform01() * (n - 2));
    c += c >= std::min(a, b);
    c += c >= std::max(a, b);
    const Eigen::Vector3d u = points[b] - points[a], v = points[c] - points[a];
    Eigen::Vector3d normal = u.cross(v);
    const double area2 = normal.norm();
    if (!(area2 > 1e-9 * u.squaredNorm() + 1e-18)) continue;  // collinear sample
    normal /= area2;
    const double offset = normal.dot(points[a]);
    double sum = 0;
    const int count = Score(points, n, normal, offset, &scratch_, &sum);
    if (count > best_count || (count == best_count && sum < best_sum)) {
      best_count = count, best_sum = sum, best_normal = normal, best_offset = offset;
      // N = log(1 − p) / log(1 − w³) for the best inlier ratio w (Hartley & Zisserman §4.7.1).
      const double w = static_cast<double>(count) / n;
      const double miss = 1.0 - w * w * w;
      const double want = miss <= 0 ? 0.0 : (miss >= 1 ? 1e9 : log_fail / std::log(miss));
      needed = std::max(config_.min_iterations, static_cast<int>(std::min(1e9, std::ceil(want))));
    }
  }
  out->iterations = it;
  if (best_count < config_.min_inliers) return false;

  // Least squares on the consensus set, re-select, refit.
  Eigen::Vector3d normal = best_normal, centroid;
  double offset = best_offset, sum = 0;
  int count = Score(points, n, normal, offset, &inlier_, &sum);
  for (int round = 0; round < 2; ++round) {
    if (!LeastSquares(points, n, inlier_, &normal, &offset, &centroid)) return false;
    if (round == 0) count = Score(points, n, normal, offset, &inlier_, &sum);
  }
  count = Score(points, n, normal, offset, &scratch_, &sum);
  if (count < config_.min_inliers) return false;
  inlier_ = scratch_;
  out->ok = true;
  out->normal = normal;
  out->offset = offset;
  out->centroid = centroid;
  out->inliers = count;
  out->rms = std::sqrt(sum / count);
  return true;
}

}  // namespace ttbot::perception
