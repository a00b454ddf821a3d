#pragma once
// Inverse kinematics of the racket (issue 3, item 4).
//
// Task: the blade centre p (3) and the blade normal n (unit, 2 DoF) — a 5-D task; the rotation
// about the normal is free (a disc), and with 7 joints that leaves 2 redundant DoF for posture
// and joint-limit avoidance.
//
// Damped least squares with a nullspace term (Nakamura; Chiaverini's damped pseudo-inverse),
// written in a basis (t1, t2) ⟂ n* so that the task is exactly 5-D:
//   r   = θ a,  a θ = the rotation turning n(q) onto n* (a ∥ n × n*, θ = ∠(n, n*))
//   e   = [p* − p(q);  t1·r;  t2·r]                        (5)
//   J5  = [J_v;  t1ᵀ J_ω;  t2ᵀ J_ω]                        (5×7; turning about n* does not count)
//   J5  = U Σ Vᵀ (SVD),  J⁺ = Σ_k σ_k/(σ_k² + λ²) v_k u_kᵀ
//   λ²  = damping² (1 − (σ_5/ε)²) when σ_5 < ε = singular_value_threshold, else 0
//         (Chiaverini 1997: undamped — exact — away from singularities, damped near them)
//   Δq  = J⁺ e + k_0 N ∇H(q),   N = V_null V_nullᵀ  (the exact 2-D nullspace of J5; the damped
//         I − J⁺J would leak posture motion into the task by λ²/(σ²+λ²))
//   H(q) = − Σ_j w_post (q_j − q_rest,j)²/2  − w_lim Σ_j ((q_j − mid_j)/(range_j/2))^(2·4)/2
// (posture attraction to q_rest plus a steep barrier near each limit; mid and range are those of
// the margined limits). Δq is scaled down so no joint moves more than max_step; q is clamped
// into [lower + margin, upper − margin] after every step, and a joint sitting on that bound
// whose step points outward is frozen (its column dropped) and the step recomputed.
// Converged when ‖p* − p‖ ≤ position_tolerance and ∠(n, n*) ≤ normal_tolerance.
// Starts, tried in turn until one converges (the first max_starts of them; else the best
// attempt is returned): (1) the seed, (2) rest, (3) the shoulder twin of rest — joints 1–3 form
// a spherical shoulder, and (q1 ± π, −q2, q3 ± π) gives the very same racket pose, so it starts
// the other shoulder branch (on the forehand side, y ≲ −0.4, the awaiting branch runs into
// joint 1's limit, and the solutions lie across q2 = 0) — still attracted to rest, (4) the
// twin attracted to itself. A twin-branch solution can be far from rest in joint space (up to
// ~3 rad on the hitting plane's forehand edge): whether the stroke to it is feasible is for the
// planner's checks (planning/plan_checks.h), not the IK. A start is abandoned when ‖e‖ falls by
// less than 10 % in 10 iterations (stuck on a bound or at a singularity); max_iterations is per
// start. A blade centre farther from the shoulder (frame 0) than the arm's reach (sum of the
// link offsets and the tool offset) is refused up front (kOutOfReach), without iterating.
//
// Velocity: racket linear velocity v* (and zero angular velocity about axes ⟂ n*) to joint
// velocity q̇ = J5⁺ [v*; 0; 0] with the same damping (no nullspace motion); exact (J5 q̇ = [v*; 0])
// away from singularities. Pass the normal at q (RacketPose) for a normal that does not turn at
// all; the IK's target normal (within normal_tolerance of it) leaves a rate of ‖ω‖·∠(n, n*).
//
// World frame, SI units; the WAM's mount and racket tool from WamConfig. Allocation-free.

#include <Eigen/Core>

#include "common/serialize.h"
#include "kinematics/wam_dh.h"
#include "models/wam_config.h"

namespace ttbot::kinematics {

struct RacketIkConfig {
  int max_iterations = 100;          ///< per start
  double position_tolerance = 1e-4;  ///< [m]
  double normal_tolerance = 1e-3;    ///< [rad]
  double damping = 0.05;             ///< largest λ of the damped pseudo-inverse [m]
  double singular_value_threshold = 0.05;  ///< ε: damping grows as σ_min of J5 falls below it [m]
  double max_step = 0.2;             ///< largest joint change per iteration [rad]
  double nullspace_gain = 0.5;       ///< k_0 [1]
  /// w_post [1]. Weak on purpose: iterating from the seed already stays near it, and a strong
  /// pull (1.0) made 1 % of warm-started replans near the forehand limit of joint 1 fail from the
  /// seed (p99 time ×6) and cost 3 % of round trips over the full joint range.
  double posture_weight = 0.2;
  double limit_weight = 1.0;         ///< w_lim [1]
  double joint_margin = 0.05;        ///< kept from every joint limit [rad]
  int max_starts = 4;                ///< starts tried in turn until one converges (1–4, see above)

  template <class A> void Serialize(A* a) {
    using common::Limits;
    a->Visit("max_iterations", &max_iterations, "iterations of the damped least squares per start", Limits::Range(1, 10000));
    a->Visit("position_tolerance", &position_tolerance, "accepted blade-centre error [m]", Limits::Range(1e-9, 0.1));
    a->Visit("normal_tolerance", &normal_tolerance, "accepted blade-normal error [rad]", Limits::Range(1e-9, 0.5));
    a->Visit("damping", &damping, "largest damping lambda of the pseudo-inverse [m]", Limits::Range(0.0, 1.0));
    a->Visit("singular_value_threshold", &singular_value_threshold,
             "smallest singular value of J5 below which damping sets in [m]", Limits::Range(1e-6, 1.0));
    a->Visit("max_step", &max_step, "largest joint change per iteration [rad]", Limits::Range(1e-3, 2.0));
    a->Visit("nullspace_gain", &nullspace_gain, "gain of the posture/limit gradient in the nullspace [1]", Limits::Range(0.0, 10.0));
    a->Visit("posture_weight", &posture_weight, "weight of the attraction to the rest posture [1]", Limits::Range(0.0, 100.0));
    a->Visit("limit_weight", &limit_weight, "weight of the joint-limit barrier [1]", Limits::Range(0.0, 100.0));
    a->Visit("joint_margin", &joint_margin, "margin kept from every joint limit [rad]", Limits::Range(0.0, 0.5));
    a->Visit("max_starts", &max_starts, "starts tried in turn: seed, rest, shoulder twin of rest, twin attracted to itself",
             Limits::Range(1, 4));
  }
};

enum class IkStatus {
  kOk = 0,
  kNotConverged,   ///< iterations used up (or stalled) away from the joint bounds
  kJointLimit,     ///< not converged with a joint on its (margined) bound
  kOutOfReach,     ///< the blade centre is beyond the arm's reach; not attempted
  kInvalidTarget,  ///< non-finite input or a zero normal; not attempted
};

const char* IkStatusName(IkStatus s);

struct IkResult {
  IkStatus status = IkStatus::kNotConverged;
  JointVector q = JointVector::Zero();  ///< the best joint angles found, always within the bounds
  double position_error = 0.0;  ///< ‖p* − p(q)‖ [m]
  double normal_error = 0.0;    ///< ∠(n(q), n*) [rad]
  int iterations = 0;           ///< over all starts
  int start = 0;                ///< the start q came from: 0 seed, 1 rest, 2 / 3 shoulder twin of rest
  bool ok() const { return status == IkStatus::kOk; }
};

class RacketIk {
 public:
  RacketIk(const models::WamConfig& wam, const RacketIkConfig& config);

  /// Joint angles with the blade centre at `position` and its normal along `normal` (need not
  /// be unit), starting from `seed`, pulled in the nullspace towards `rest`. q (dim 7) [rad].
  /// Never throws; bad input gives kInvalidTarget.
  IkResult Solve(const Eigen::Vector3d& position, const Eigen::Vector3d& normal, const JointVector& seed,
                 const JointVector& rest) const;

  /// q̇ (dim 7) [rad/s] giving the blade centre velocity `velocity` [m/s] with the normal (about
  /// `normal`, need not be unit) not turning, at q.
  JointVector JointVelocity(const JointVector& q, const Eigen::Vector3d& normal,
                            const Eigen::Vector3d& velocity) const;

  /// Blade centre and normal at q (forward kinematics with the racket tool).
  void RacketPose(const JointVector& q, Eigen::Vector3d* position, Eigen::Vector3d* normal) const;

  const RacketIkConfig& config() const { return config_; }
  /// Bound on the distance from the shoulder (frame 0 origin) to the blade centre [m].
  double reach() const { return reach_; }
  /// The bounds Solve keeps q in: the joint limits minus joint_margin.
  const JointVector& lower() const { return lower_; }
  const JointVector& upper() const { return upper_; }

 private:
  double Damping2(double sigma_min) const;
  // One start of the iteration from *q; true when converged. Fills the errors and iterations.
  bool Iterate(const Eigen::Vector3d& position, const Eigen::Vector3d& n_target, const Eigen::Vector3d& t1,
               const Eigen::Vector3d& t2, const JointVector& rest, JointVector* q, IkResult* out) const;

  models::WamConfig wam_;
  RacketIkConfig config_;
  Eigen::Isometry3d base_;
  Eigen::Isometry3d tool_;
  JointVector lower_, upper_;
  double reach_ = 0.0;
};

}  // namespace ttbot::kinematics
