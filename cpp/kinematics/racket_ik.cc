#include "kinematics/racket_ik.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

#include <Eigen/SVD>

namespace ttbot::kinematics {
namespace {

using Matrix57 = Eigen::Matrix<double, 5, kWamDof>;
using Vector5 = Eigen::Matrix<double, 5, 1>;

// A start that has not cut its error ‖e‖ by 10 % in 10 iterations is stuck (a local minimum on a
// joint bound, or a singular pose): converging starts cut it far faster (max_step moves of
// 0.2 rad, then quadratic convergence).
constexpr int kStallWindow = 10;
constexpr double kStallRatio = 0.9;

// The WAM's shoulder (joints 1–3) is spherical, and Rz(a) Rx(−π/2) Rz(b) Rx(π/2) Rz(c) is the
// same rotation for (a, b, c) and (a ± π, −b, c ± π): the twin has the same racket pose and
// starts the iteration in the other shoulder branch.
double HalfTurn(double a) { return a > 0.0 ? a - M_PI : a + M_PI; }
JointVector ShoulderTwin(const JointVector& q) {
  JointVector t = q;
  t[0] = HalfTurn(q[0]);
  t[1] = -q[1];
  t[2] = HalfTurn(q[2]);
  return t;
}

// Two unit vectors completing n (unit) to a right-handed orthonormal basis.
void PerpendicularBasis(const Eigen::Vector3d& n, Eigen::Vector3d* t1, Eigen::Vector3d* t2) {
  const Eigen::Vector3d helper = std::abs(n.x()) < 0.9 ? Eigen::Vector3d::UnitX() : Eigen::Vector3d::UnitY();
  *t1 = n.cross(helper).normalized();
  *t2 = n.cross(*t1);
}

// Rotation vector (axis · angle) turning n onto n_target (both unit), ⟂ both; its norm is the angle.
Eigen::Vector3d NormalRotationError(const Eigen::Vector3d& n, const Eigen::Vector3d& n_target, double* angle) {
  const Eigen::Vector3d s = n.cross(n_target);
  const double sn = s.norm();
  *angle = std::atan2(sn, n.dot(n_target));
  if (sn > 1e-12) return s * (*angle / sn);
  if (*angle < 1.0) return Eigen::Vector3d::Zero();
  Eigen::Vector3d t1, t2;  // antiparallel: any axis ⟂ n turns it over
  PerpendicularBasis(n, &t1, &t2);
  return t1 * *angle;
}

// J5 = [J_v; t1ᵀ J_ω; t2ᵀ J_ω]: the rows of the 6×7 Jacobian that the 5-D task sees.
Matrix57 TaskJacobian(const WamJacobianMatrix& j6, const Eigen::Vector3d& t1, const Eigen::Vector3d& t2) {
  Matrix57 j5;
  j5.topRows<3>() = j6.topRows<3>();
  j5.row(3) = t1.transpose() * j6.bottomRows<3>();
  j5.row(4) = t2.transpose() * j6.bottomRows<3>();
  return j5;
}

}  // namespace

const char* IkStatusName(IkStatus s) {
  switch (s) {
    case IkStatus::kOk: return "ok";
    case IkStatus::kNotConverged: return "not_converged";
    case IkStatus::kJointLimit: return "joint_limit";
    case IkStatus::kOutOfReach: return "out_of_reach";
    case IkStatus::kInvalidTarget: return "invalid_target";
  }
  return "unknown";
}

RacketIk::RacketIk(const models::WamConfig& wam, const RacketIkConfig& config)
    : wam_(wam), config_(config), base_(wam.base()), tool_(wam.tool()) {
  for (int i = 0; i < kWamDof; ++i) {
    lower_[i] = wam.joint_lower[i] + config.joint_margin;
    upper_[i] = wam.joint_upper[i] - config.joint_margin;
    if (!(lower_[i] < upper_[i])) throw std::invalid_argument("RacketIk: joint_margin leaves no range for a joint");
  }
  // Every link turns its offset but keeps its length, so the blade centre is never farther from
  // the origin of frame 0 than the sum of the offsets' lengths.
  reach_ = tool_.translation().norm();
  for (const DhRow& row : kWamDhTable) reach_ += std::hypot(row.a, row.d);
}

void RacketIk::RacketPose(const JointVector& q, Eigen::Vector3d* position, Eigen::Vector3d* normal) const {
  WamFrames f;
  WamForwardKinematics(q, base_, tool_, &f);
  *position = f.tool.translation();
  *normal = f.tool.linear().col(2);
}

double RacketIk::Damping2(double sigma_min) const {
  const double eps = config_.singular_value_threshold;
  if (sigma_min >= eps) return 0.0;
  const double r = sigma_min / eps;
  return config_.damping * config_.damping * (1.0 - r * r);
}

bool RacketIk::Iterate(const Eigen::Vector3d& position, const Eigen::Vector3d& n_target, const Eigen::Vector3d& t1,
                       const Eigen::Vector3d& t2, const JointVector& rest, JointVector* q, IkResult* out) const {
  const RacketIkConfig& c = config_;
  WamFrames f;
  double error_before = std::numeric_limits<double>::infinity();  // ‖e‖ kStallWindow iterations ago
  for (int it = 0;; ++it) {
    WamForwardKinematics(*q, base_, tool_, &f);
    const Eigen::Vector3d ep = position - f.tool.translation();
    double angle = 0.0;
    const Eigen::Vector3d er = NormalRotationError(f.tool.linear().col(2), n_target, &angle);
    out->position_error = ep.norm();
    out->normal_error = angle;
    if (out->position_error <= c.position_tolerance && angle <= c.normal_tolerance) return true;
    if (it == c.max_iterations) return false;
    Vector5 e;
    e << ep, t1.dot(er), t2.dot(er);
    if (it % kStallWindow == 0) {
      if (e.norm() > kStallRatio * error_before) return false;  // stuck in a local minimum
      error_before = e.norm();
    }
    ++out->iterations;

    const Matrix57 j5_full = TaskJacobian(WamToolJacobian(f), t1, t2);

    // ∇H: attraction to rest plus the barrier ((q − mid)/(range/2))^8 at each limit.
    JointVector grad;
    for (int i = 0; i < kWamDof; ++i) {
      const double half = 0.5 * (upper_[i] - lower_[i]);
      const double u = ((*q)[i] - 0.5 * (upper_[i] + lower_[i])) / half;
      const double u2 = u * u;
      grad[i] = -c.posture_weight * ((*q)[i] - rest[i]) - c.limit_weight * 4.0 * u2 * u2 * u2 * u / half;
    }

    // Joints on a bound whose step points out of range are frozen (their column dropped) and
    // the step recomputed, so the others make up the task instead of the clamp eating it.
    Eigen::Matrix<double, kWamDof, 1> active = Eigen::Matrix<double, kWamDof, 1>::Ones();
    JointVector dq;
    for (int pass = 0; pass <= kWamDof; ++pass) {
      const Matrix57 j5 = j5_full * active.asDiagonal();
      const Eigen::JacobiSVD<Matrix57> svd(j5, Eigen::ComputeFullU | Eigen::ComputeFullV);
      const Vector5& s = svd.singularValues();
      const double lambda2 = Damping2(s[4]);
      Vector5 ue = svd.matrixU().transpose() * e;
      for (int k = 0; k < 5; ++k) ue[k] = s[k] > 0.0 ? ue[k] * s[k] / (s[k] * s[k] + lambda2) : 0.0;
      const auto v = svd.matrixV();
      dq = v.leftCols<5>() * ue;
      // Exact nullspace of J5 (not I − J⁺J of the damped inverse, which leaks posture motion
      // into the task by λ²/(σ²+λ²) and stalls the task error above the tolerance).
      dq += c.nullspace_gain * (active.asDiagonal() * (v.rightCols<2>() * (v.rightCols<2>().transpose() * grad)));
      const double largest = dq.cwiseAbs().maxCoeff();
      if (largest > c.max_step) dq *= c.max_step / largest;
      bool changed = false;
      for (int i = 0; i < kWamDof; ++i) {
        if (active[i] == 0.0) continue;
        if (((*q)[i] <= lower_[i] && dq[i] < 0.0) || ((*q)[i] >= upper_[i] && dq[i] > 0.0)) {
          active[i] = 0.0;
          changed = true;
        }
      }
      if (!changed) break;
    }
    *q = (*q + dq).cwiseMax(lower_).cwiseMin(upper_);
    if (dq.cwiseAbs().maxCoeff() < 1e-12) return false;  // stalled (every useful joint frozen)
  }
}

IkResult RacketIk::Solve(const Eigen::Vector3d& position, const Eigen::Vector3d& normal, const JointVector& seed,
                         const JointVector& rest) const {
  IkResult r;
  r.q = seed.cwiseMax(lower_).cwiseMin(upper_);
  const double nn = normal.norm();
  if (!position.allFinite() || !normal.allFinite() || !seed.allFinite() || !rest.allFinite() || !(nn > 1e-9)) {
    r.q = r.q.allFinite() ? r.q : wam_.awaiting().cwiseMax(lower_).cwiseMin(upper_);
    r.status = IkStatus::kInvalidTarget;
    r.position_error = r.normal_error = std::numeric_limits<double>::infinity();
    return r;
  }
  const Eigen::Vector3d n_target = normal / nn;
  Eigen::Vector3d t1, t2;
  PerpendicularBasis(n_target, &t1, &t2);

  if ((position - base_.translation()).norm() > reach_) {
    Eigen::Vector3d p, n;
    RacketPose(r.q, &p, &n);
    r.position_error = (position - p).norm();
    r.normal_error = std::atan2(n.cross(n_target).norm(), n.dot(n_target));
    r.status = IkStatus::kOutOfReach;
    return r;
  }

  // Starts (max_starts of them): the seed; rest; the shoulder twin of rest, attracted to rest;
  // the twin attracted to itself. The first that converges wins, else the best attempt.
  const JointVector rest_c = rest.cwiseMax(lower_).cwiseMin(upper_);
  const JointVector twin = ShoulderTwin(rest_c).cwiseMax(lower_).cwiseMin(upper_);
  const JointVector* const starts[4][2] = {{&r.q, &rest_c}, {&rest_c, &rest_c}, {&twin, &rest_c}, {&twin, &twin}};
  IkResult best;
  double best_cost = std::numeric_limits<double>::infinity();
  int total_iterations = 0;
  for (int start = 0; start < std::min(config_.max_starts, 4); ++start) {
    if (start == 1 && (rest_c - r.q).cwiseAbs().maxCoeff() < 1e-9) continue;  // the seed was rest
    IkResult attempt;
    JointVector q = *starts[start][0];
    const bool ok = Iterate(position, n_target, t1, t2, *starts[start][1], &q, &attempt);
    total_iterations += attempt.iterations;
    attempt.q = q;
    attempt.start = start;
    const bool at_bound = ((q - lower_).minCoeff() < 1e-9) || ((upper_ - q).minCoeff() < 1e-9);
    attempt.status = ok ? IkStatus::kOk : at_bound ? IkStatus::kJointLimit : IkStatus::kNotConverged;
    const double cost =
        attempt.position_error / config_.position_tolerance + attempt.normal_error / config_.normal_tolerance;
    if (ok || cost < best_cost) best = attempt, best_cost = cost;
    if (ok) break;
  }
  best.iterations = total_iterations;
  return best;
}

JointVector RacketIk::JointVelocity(const JointVector& q, const Eigen::Vector3d& normal,
                                    const Eigen::Vector3d& velocity) const {
  Eigen::Vector3d t1, t2;
  PerpendicularBasis(normal.normalized(), &t1, &t2);
  WamFrames f;
  WamForwardKinematics(q, base_, tool_, &f);
  const Matrix57 j5 = TaskJacobian(WamToolJacobian(f), t1, t2);
  const Eigen::JacobiSVD<Matrix57> svd(j5, Eigen::ComputeFullU | Eigen::ComputeFullV);
  const Vector5& s = svd.singularValues();
  const double lambda2 = Damping2(s[4]);
  Vector5 e;
  e << velocity, 0.0, 0.0;
  Vector5 ue = svd.matrixU().transpose() * e;
  for (int k = 0; k < 5; ++k) ue[k] = s[k] > 0.0 ? ue[k] * s[k] / (s[k] * s[k] + lambda2) : 0.0;
  return svd.matrixV().leftCols<5>() * ue;
}

}  // namespace ttbot::kinematics
