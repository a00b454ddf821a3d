#include "planning/plan_checks.h"

#include <algorithm>
#include <cmath>

namespace ttbot::planning {
namespace {

// The table's keep-out volume of the header comment for a point needing `clearance`.
struct KeepOut {
  double half_x, half_y, top;
  bool Contains(const Eigen::Vector3d& p, double clearance) const {
    return std::abs(p.x()) <= half_x && std::abs(p.y()) <= half_y && p.z() <= top + clearance;
  }
};

}  // namespace

const char* PlanIssueName(PlanIssue issue) {
  switch (issue) {
    case PlanIssue::kNone: return "";
    case PlanIssue::kVelocityLimit: return "velocity_limit";
    case PlanIssue::kAccelerationLimit: return "acceleration_limit";
    case PlanIssue::kJointLimit: return "joint_limit";
    case PlanIssue::kArmOverTable: return "arm_over_table";
    case PlanIssue::kRacketOverTable: return "racket_over_table";
  }
  return "unknown";
}

PlanCheck CheckPlan(const Quintic& plan, const models::WamConfig& wam, const models::TableConfig& table,
                    const models::RacketGeometry& racket, const PlanLimitsConfig& limits) {
  constexpr int kDof = Quintic::kDof;
  PlanCheck out;

  // Feasibility, analytically: the joint that exceeds its limit by the largest ratio.
  const QuinticPeaks peaks = plan.Peaks();
  double worst = 1.0;
  for (int j = 0; j < kDof; ++j) {
    const double rv = peaks.velocity[j] / (limits.velocity_fraction * wam.velocity_limit[j]);
    const double ra = peaks.acceleration[j] / (limits.acceleration_fraction * wam.acceleration_limit[j]);
    if (rv > worst) {
      worst = rv;
      out = {false, true, PlanIssue::kVelocityLimit, j, peaks.velocity_time[j], peaks.velocity[j]};
    }
    if (ra > worst) {
      worst = ra;
      out = {false, true, PlanIssue::kAccelerationLimit, j, peaks.acceleration_time[j], peaks.acceleration[j]};
    }
  }

  // Safety, sampled: the first offending sample wins and replaces any feasibility reason.
  const Eigen::Isometry3d base = wam.base(), tool = wam.tool();
  const KeepOut keep{table.half_length() + limits.footprint_margin, table.half_width() + limits.footprint_margin,
                     table.height};
  const double rim_clearance =
      limits.racket_clearance + racket.half_thickness + racket.radius * (1.0 - std::cos(M_PI / 8));
  Eigen::Vector3d rim[8];  // blade frame
  for (int k = 0; k < 8; ++k) rim[k] = racket.radius * Eigen::Vector3d(std::cos(k * M_PI / 4), std::sin(k * M_PI / 4), 0.0);
  const int n_inner = std::min(std::max(limits.segment_points, 0), PlanLimitsConfig::kMaxSegmentPoints);

  auto unsafe = [&](PlanIssue issue, int index, double t, double value) {
    out.safe = false;
    out.reason = issue;
    out.index = index;
    out.time = t;
    out.value = value;
    return out;
  };

  const double T = plan.duration();
  kinematics::WamFrames frames;
  JointVector q;
  for (int k = 0;; ++k) {
    const double t = std::min(k * limits.sample_step, T);
    plan.Evaluate(t, &q, nullptr, nullptr);
    for (int j = 0; j < kDof; ++j) {
      if (q[j] < wam.joint_lower[j] + limits.joint_margin || q[j] > wam.joint_upper[j] - limits.joint_margin)
        return unsafe(PlanIssue::kJointLimit, j, t, q[j]);
    }
    kinematics::WamForwardKinematics(q, base, tool, &frames);
    // Links 1..7: frame i−1 → frame i.
    for (int i = 1; i <= kDof; ++i) {
      const Eigen::Vector3d a = frames.frame[i - 1].translation(), b = frames.frame[i].translation();
      if (keep.Contains(b, limits.link_clearance)) return unsafe(PlanIssue::kArmOverTable, i, t, b.z());
      if ((b - a).squaredNorm() < 1e-18) continue;
      for (int m = 1; m <= n_inner; ++m) {
        const Eigen::Vector3d p = a + (b - a) * (static_cast<double>(m) / (n_inner + 1));
        if (keep.Contains(p, limits.link_clearance)) return unsafe(PlanIssue::kArmOverTable, i, t, p.z());
      }
    }
    // The racket: rim, then the handle's interior points.
    for (int r = 0; r < 8; ++r) {
      const Eigen::Vector3d p = frames.tool * rim[r];
      if (keep.Contains(p, rim_clearance)) return unsafe(PlanIssue::kRacketOverTable, r, t, p.z());
    }
    const Eigen::Vector3d flange = frames.frame[kDof].translation(), centre = frames.tool.translation();
    for (int m = 1; m <= n_inner; ++m) {
      const Eigen::Vector3d p = flange + (centre - flange) * (static_cast<double>(m) / (n_inner + 1));
      if (keep.Contains(p, rim_clearance)) return unsafe(PlanIssue::kRacketOverTable, 8, t, p.z());
    }
    if (t >= T) break;
  }
  return out;
}

}  // namespace ttbot::planning
