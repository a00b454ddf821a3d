#pragma once
// Computed-torque (inverse-dynamics) joint controller for the WAM, on MuJoCo's model of it:
//
//   a   = q̈_des + Kp (q_des − q) + Kd (q̇_des − q̇)                      [rad/s²]
//   a_f = a + M(q)⁻¹ h B a                                                 [rad/s²]
//   τ_u = ID(q, q̇, a_f)                                                    [N m]
//   τ   = clamp(τ_u, −τ_max, τ_max),   saturated_i = (|τ_u,i| > τ_max,i)
//
// ID is mj_inverse: M(q) a_f + c(q, q̇) + g(q) − passive(q̇) − constraint(a_f), with M including
// the rotor armature and the constraint term the joint Coulomb friction (and limits, when
// touched). Why a_f and not a: MuJoCo 2.2.2's Euler integrator treats joint damping B implicitly.
// Forward dynamics first finds the explicit acceleration a_f (M a_f = τ + passive − bias +
// constraint), then integrates q̇ with a solving (M + h B) a = M a_f. Asking ID for a_f = a +
// M⁻¹ h B a therefore makes the step's acceleration exactly a (h = model timestep; 2.2.2 has no
// discrete-time inverse flag). This equals ID(a) + h B a when the constraint force does not
// depend on the acceleration, but Coulomb friction in its soft, not-yet-sliding zone does, and on
// the light wrist joints the simpler form is off by ~1 rad/s². With a perfect model the closed
// loop is ë + Kd ė + Kp e = 0 per joint, so Kp [1/s²] and Kd [1/s] are in acceleration units:
// ω_n = √Kp, ζ = Kd / (2 √Kp).
//
// Timing: a control tick of 2 ms drives two 1 ms physics steps (zero-order hold); the feed-forward
// is exact for the first step and O(h) off for the second, which the PD absorbs.
//
// Realtime: Compute() allocates nothing (the scratch mjData is made in the constructor) and costs
// one mj_inverse plus one back-substitution with M (a few µs for 7 DoF). The controller keeps a pointer to the model: the model
// must outlive it. Not thread-safe (one scratch per controller).

#include <array>

#include <mujoco/mujoco.h>

#include "common/serialize.h"
#include "kinematics/wam_dh.h"
#include "models/mujoco_model.h"

namespace ttbot::control {

using kinematics::JointVector;

struct ControllerConfig {
  /// ω_n = 40 rad/s, critically damped: fast against the 2 ms tick (ω_n T = 0.08), slow enough
  /// that sensor noise on q̇ stays small in τ.
  std::array<double, 7> kp = {1600, 1600, 1600, 1600, 1600, 1600, 1600};  ///< [1/s²]
  std::array<double, 7> kd = {80, 80, 80, 80, 80, 80, 80};                ///< [1/s]

  template <class A> void Serialize(A* a) {
    using common::Limits;
    a->Visit("kp", &kp, "position gain per joint, acceleration units [1/s^2]", Limits::AtLeast(0));
    a->Visit("kd", &kd, "velocity gain per joint, acceleration units [1/s]", Limits::AtLeast(0));
  }
};

struct ControllerOutput {
  JointVector torque = JointVector::Zero();              ///< to apply (saturated) [N m]
  JointVector torque_unsaturated = JointVector::Zero();  ///< before clamping [N m]
  JointVector acceleration_command = JointVector::Zero();  ///< a [rad/s²]
  JointVector explicit_acceleration = JointVector::Zero(); ///< a_f, what ID was asked for [rad/s²]
  std::array<bool, 7> saturated = {};                    ///< per joint: |τ_u| > τ_max
  bool any_saturated = false;
};

class InverseDynamicsController {
 public:
  /// `model` must hold exactly the 7 WAM dofs (nv = 7, hinge joints 0..6) and 7 direct motors
  /// (actuator i on joint i, gear 1, ctrllimited); torque limits are the motors' ctrlrange.
  /// Throws std::invalid_argument otherwise.
  InverseDynamicsController(const mjModel* model, const ControllerConfig& config);
  InverseDynamicsController(const models::MujocoModel& model, const ControllerConfig& config)
      : InverseDynamicsController(model.model(), config) {}

  /// One control tick. q, qd: measured [rad, rad/s]; q_des, qd_des, qdd_des: desired (dim 7).
  const ControllerOutput& Compute(const JointVector& q, const JointVector& qd, const JointVector& q_des,
                                  const JointVector& qd_des, const JointVector& qdd_des);

  const ControllerOutput& output() const { return out_; }
  const JointVector& torque_limit() const { return tau_max_; }
  const ControllerConfig& config() const { return config_; }

 private:
  const mjModel* model_;
  models::MujocoData scratch_;
  ControllerConfig config_;
  JointVector kp_, kd_, tau_max_, implicit_damping_;  // implicit_damping_ = h · B
  JointVector damping_force_;  // scratch: h B a
  JointVector tau_id_;         // scratch: ID torque when there is no constraint row
  ControllerOutput out_;
};

}  // namespace ttbot::control
