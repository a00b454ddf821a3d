#include "control/safety_supervisor.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

namespace ttbot::control {
namespace {

bool AllFinite(const JointVector* v) { return v == nullptr || v->allFinite(); }

}  // namespace

const char* SafetyFaultName(SafetyFault f) {
  switch (f) {
    case SafetyFault::kNone: return "";
    case SafetyFault::kJointPosition: return "joint_position";
    case SafetyFault::kJointVelocity: return "joint_velocity";
    case SafetyFault::kTorque: return "torque";
    case SafetyFault::kArmOverTable: return "arm_over_table";
    case SafetyFault::kRacketOverTable: return "racket_over_table";
    case SafetyFault::kLoopOverrun: return "loop_overrun";
    case SafetyFault::kStaleBall: return "stale_ball";
    case SafetyFault::kNonFinite: return "non_finite";
  }
  return "unknown";
}

SafetySupervisor::SafetySupervisor(const SafetyConfig& config, const models::WamConfig& wam,
                                   const models::TableConfig& table, const models::RacketGeometry& racket,
                                   double period)
    : config_(config),
      wam_(wam),
      table_(table),
      racket_(racket),
      clearance_{config.link_clearance, config.racket_clearance, config.footprint_margin, 3},
      base_(wam.base()),
      tool_(wam.tool()),
      period_(period) {
  if (!(period > 0)) throw std::invalid_argument("SafetySupervisor: the control period must be > 0");
  for (int j = 0; j < 7; ++j) {
    lower_[j] = wam.joint_lower[j] - config.position_tolerance;
    upper_[j] = wam.joint_upper[j] + config.position_tolerance;
  }
  if (config_.overrun_periods < 2) throw std::invalid_argument("SafetySupervisor: overrun_periods must be >= 2");
}

SafetyVerdict SafetySupervisor::FirstViolation(const SafetyTick& k) {
  using F = SafetyFault;
  const double nan = std::numeric_limits<double>::quiet_NaN();
  // Non-finite first: every other check would compare NaN and pass.
  const JointVector* all[] = {k.q, k.qd, k.q_des, k.qd_des, k.qdd_des, k.torque};
  for (const JointVector* v : all)
    if (!AllFinite(v)) {
      int j = 0;
      while (j < 7 && std::isfinite((*v)[j])) ++j;
      return {F::kNonFinite, j, (*v)[j], nan, k.t};
    }
  if (have_last_t_ && k.t - last_t_ > config_.overrun_periods * period_)
    return {F::kLoopOverrun, -1, k.t - last_t_, config_.overrun_periods * period_, k.t};
  const JointVector& q = *k.q;
  for (int j = 0; j < 7; ++j) {
    // A recovering joint's widened bound closes again once it is back in its range.
    const double lo0 = wam_.joint_lower[j] - config_.position_tolerance, hi0 = wam_.joint_upper[j] + config_.position_tolerance;
    if (q[j] >= lo0) lower_[j] = lo0;
    if (q[j] <= hi0) upper_[j] = hi0;
    if (q[j] < lower_[j]) return {F::kJointPosition, j, q[j], lower_[j], k.t};
    if (q[j] > upper_[j]) return {F::kJointPosition, j, q[j], upper_[j], k.t};
  }
  for (int j = 0; j < 7; ++j) {
    const double vmax = config_.velocity_factor * wam_.velocity_limit[j];
    if (std::abs((*k.qd)[j]) > vmax) return {F::kJointVelocity, j, (*k.qd)[j], vmax, k.t};
  }
  if (k.torque)
    for (int j = 0; j < 7; ++j) {
      const double tmax = wam_.torque_limit[j] * (1.0 + config_.torque_tolerance);
      if (std::abs((*k.torque)[j]) > tmax) return {F::kTorque, j, (*k.torque)[j], tmax, k.t};
    }
  kinematics::WamForwardKinematics(q, base_, tool_, &frames_);
  const kinematics::ClearanceViolation c = kinematics::CheckTableClearance(frames_, table_, racket_, clearance_);
  if (!c) clearance_waived_ = false;
  if (c && !clearance_waived_) {
    const bool arm = c.part == kinematics::ClearanceViolation::Part::kArm;
    return {arm ? F::kArmOverTable : F::kRacketOverTable, c.index, c.z,
            table_.height + (arm ? config_.link_clearance : config_.racket_clearance), k.t};
  }
  if (k.stroke_running && !(k.ball_age <= config_.ball_stale_s))
    return {F::kStaleBall, -1, k.ball_age, config_.ball_stale_s, k.t};
  return {};
}

bool SafetySupervisor::Check(const SafetyTick& k) {
  if (k.q && k.q->allFinite()) last_q_ = *k.q;
  if (k.qd && k.qd->allFinite()) last_qd_ = *k.qd;
  if (!config_.enabled) {
    last_t_ = k.t;
    have_last_t_ = true;
    return false;
  }
  if (!faulted_) {
    const SafetyVerdict v = FirstViolation(k);
    if (v.fault != SafetyFault::kNone) {
      fault_ = v;
      faulted_ = true;
      at_rest_ = holding_ = false;
      ++faults_;
    }
  }
  last_t_ = k.t;
  have_last_t_ = true;
  return faulted_;
}

void SafetySupervisor::StopReference(const JointVector& q, const JointVector& qd, JointVector* q_des,
                                     JointVector* qd_des, JointVector* qdd_des) {
  const JointVector qm = q.allFinite() ? q : last_q_;
  const JointVector qdm = qd.allFinite() ? qd : last_qd_;
  at_rest_ = (qdm.array().abs() < config_.rest_speed).all();
  if (at_rest_ && !holding_) {
    holding_ = true;
    hold_q_ = qm;
  }
  // Damping: q_des follows the arm, so the PD's position term is zero and a = −K_d q̇; once at
  // rest the arm is held where it stopped.
  *q_des = holding_ ? hold_q_ : qm;
  qd_des->setZero();
  qdd_des->setZero();
}

bool SafetySupervisor::Reset(double t) {
  if (!faulted_) return true;
  if (!at_rest_) return false;
  faulted_ = holding_ = at_rest_ = false;
  last_t_ = t;  // a reset is not an overrun
  // Recovery (header): joints past a limit may only move back; the keep-out waits until left.
  for (int j = 0; j < 7; ++j) {
    lower_[j] = std::min(wam_.joint_lower[j] - config_.position_tolerance, last_q_[j] - config_.position_tolerance);
    upper_[j] = std::max(wam_.joint_upper[j] + config_.position_tolerance, last_q_[j] + config_.position_tolerance);
  }
  kinematics::WamForwardKinematics(last_q_, base_, tool_, &frames_);
  clearance_waived_ = static_cast<bool>(kinematics::CheckTableClearance(frames_, table_, racket_, clearance_));
  return true;
}

}  // namespace ttbot::control
