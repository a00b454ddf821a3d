#pragma once
// Inverse kinematics of the racket (issue 3, item 4).
//
// Task: the blade centre p (3) and the blade normal n (unit, 2 DoF) — a 5-D task; the rotation
// about the normal is free (a disc), and with 7 joints that leaves 2 redundant DoF for posture
// and joint-limit avoidance.
//
// Damped least squares with a nullspace term (Nakamura; Chiaverini's damped pseudo-inverse):
//   e   = [p* − p(q);  n(q) × n*]                          (5-D error written as 6-D; the
//                                                           ω component along n* is ignored)
//   J5  = [J_v; P J_ω]  with P = I − n* n*ᵀ                 (rotation about n* does not count)
//   J⁺  = J5ᵀ (J5 J5ᵀ + λ² I)⁻¹,   λ² = damping²  (raised near singularity by the manipulability)
//   Δq  = J⁺ e + (I − J⁺ J5) k_0 ∇H(q)
//   H(q) = − Σ_j w_post (q_j − q_rest,j)²/2  − w_lim Σ_j ((q_j − mid_j)/(range_j/2))^(2·4)/2
// (posture attraction to q_rest plus a steep barrier near each limit), step clamped to
// max_step per joint, q clamped into [lower + margin, upper − margin] after every step.
// Converged when ‖p* − p‖ ≤ position_tolerance and ∠(n, n*) ≤ normal_tolerance.
//
// Velocity: racket linear velocity v* (and zero angular velocity about axes ⟂ n*) to joint
// velocity q̇ = J5⁺ [v*; 0] with the same damping (no nullspace motion).
//
// World frame, SI units; the WAM's mount and racket tool from WamConfig. Allocation-free.

#include <Eigen/Core>

#include "common/serialize.h"
#include "kinematics/wam_dh.h"
#include "world/wam_config.h"

namespace ttbot::kinematics {

struct RacketIkConfig {
  int max_iterations = 100;
  double position_tolerance = 1e-4;  ///< [m]
  double normal_tolerance = 1e-3;    ///< [rad]
  double damping = 0.02;             ///< λ of the damped pseudo-inverse [m]
  double max_step = 0.2;             ///< largest joint change per iteration [rad]
  double nullspace_gain = 0.5;       ///< k_0 [1]
  double posture_weight = 1.0;       ///< w_post [1]
  double limit_weight = 1.0;         ///< w_lim [1]
  double joint_margin = 0.05;        ///< kept from every joint limit [rad]

  template <class A> void Serialize(A* a) {
    using common::Limits;
    a->Visit("max_iterations", &max_iterations, "iterations of the damped least squares", Limits::Range(1, 10000));
    a->Visit("position_tolerance", &position_tolerance, "accepted blade-centre error [m]", Limits::Range(1e-9, 0.1));
    a->Visit("normal_tolerance", &normal_tolerance, "accepted blade-normal error [rad]", Limits::Range(1e-9, 0.5));
    a->Visit("damping", &damping, "damping lambda of the pseudo-inverse [m]", Limits::Range(0.0, 1.0));
    a->Visit("max_step", &max_step, "largest joint change per iteration [rad]", Limits::Range(1e-3, 2.0));
    a->Visit("nullspace_gain", &nullspace_gain, "gain of the posture/limit gradient in the nullspace [1]", Limits::Range(0.0, 10.0));
    a->Visit("posture_weight", &posture_weight, "weight of the attraction to the rest posture [1]", Limits::Range(0.0, 100.0));
    a->Visit("limit_weight", &limit_weight, "weight of the joint-limit barrier [1]", Limits::Range(0.0, 100.0));
    a->Visit("joint_margin", &joint_margin, "margin kept from every joint limit [rad]", Limits::Range(0.0, 0.5));
  }
};

enum class IkStatus { kOk = 0, kNotConverged, kJointLimit };

const char* IkStatusName(IkStatus s);

struct IkResult {
  IkStatus status = IkStatus::kNotConverged;
  JointVector q = JointVector::Zero();
  double position_error = 0.0;  ///< [m]
  double normal_error = 0.0;    ///< [rad]
  int iterations = 0;
};

class RacketIk {
 public:
  RacketIk(const world::WamConfig& wam, const RacketIkConfig& config);

  /// Joint angles with the blade centre at `position` and its normal along `normal` (need not
  /// be unit), starting from `seed`, pulled in the nullspace towards `rest`.
  IkResult Solve(const Eigen::Vector3d& position, const Eigen::Vector3d& normal, const JointVector& seed,
                 const JointVector& rest) const;

  /// q̇ giving the blade centre velocity `velocity` with the normal not turning, at q.
  JointVector JointVelocity(const JointVector& q, const Eigen::Vector3d& normal,
                            const Eigen::Vector3d& velocity) const;

  /// Blade centre and normal at q (forward kinematics with the racket tool).
  void RacketPose(const JointVector& q, Eigen::Vector3d* position, Eigen::Vector3d* normal) const;

  const RacketIkConfig& config() const { return config_; }

 private:
  world::WamConfig wam_;
  RacketIkConfig config_;
  Eigen::Isometry3d base_;
  Eigen::Isometry3d tool_;
  JointVector lower_, upper_;
};

}  // namespace ttbot::kinematics
