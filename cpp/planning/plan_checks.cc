#include "planning/plan_checks.h"

#include <algorithm>
#include <cmath>

namespace ttbot::planning {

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
  const kinematics::TableClearance clearance{limits.link_clearance, limits.racket_clearance, limits.footprint_margin,
                                             limits.segment_points};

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
    const kinematics::ClearanceViolation v = kinematics::CheckTableClearance(frames, table, racket, clearance);
    if (v) {
      const PlanIssue issue = v.part == kinematics::ClearanceViolation::Part::kArm ? PlanIssue::kArmOverTable
                                                                                  : PlanIssue::kRacketOverTable;
      return unsafe(issue, v.index, t, v.z);
    }
    if (t >= T) break;
  }
  return out;
}

}  // namespace ttbot::planning
