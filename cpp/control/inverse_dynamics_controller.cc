#include "control/inverse_dynamics_controller.h"

#include <stdexcept>
#include <string>

namespace ttbot::control {

InverseDynamicsController::InverseDynamicsController(const mjModel* model, const ControllerConfig& config)
    : model_(model), config_(config) {
  if (!model) throw std::invalid_argument("InverseDynamicsController: null model");
  const mjModel* m = model_;
  constexpr int n = kinematics::kWamDof;
  if (m->nv != n || m->nq != n || m->nu != n)
    throw std::invalid_argument("InverseDynamicsController: model must have nq = nv = nu = 7 (got nq=" +
                                std::to_string(m->nq) + " nv=" + std::to_string(m->nv) + " nu=" + std::to_string(m->nu) + ")");
  for (int i = 0; i < n; ++i) {
    const std::string a = "actuator " + std::to_string(i);
    if (m->jnt_type[i] != mjJNT_HINGE || m->jnt_dofadr[i] != i || m->jnt_qposadr[i] != i)
      throw std::invalid_argument("InverseDynamicsController: joint " + std::to_string(i) + " is not hinge dof " + std::to_string(i));
    if (m->actuator_trntype[i] != mjTRN_JOINT || m->actuator_trnid[2 * i] != i || m->actuator_gear[6 * i] != 1.0 ||
        m->actuator_dyntype[i] != mjDYN_NONE || m->actuator_gaintype[i] != mjGAIN_FIXED ||
        m->actuator_gainprm[mjNGAIN * i] != 1.0 || m->actuator_biastype[i] != mjBIAS_NONE)
      throw std::invalid_argument("InverseDynamicsController: " + a + " is not a direct unit-gear motor on joint " + std::to_string(i));
    if (!m->actuator_ctrllimited[i] || m->actuator_ctrlrange[2 * i + 1] <= 0.0 ||
        m->actuator_ctrlrange[2 * i] != -m->actuator_ctrlrange[2 * i + 1])
      throw std::invalid_argument("InverseDynamicsController: " + a + " needs a symmetric ctrlrange");
    tau_max_[i] = m->actuator_ctrlrange[2 * i + 1];
    implicit_damping_[i] = m->opt.integrator == mjINT_EULER ? m->opt.timestep * m->dof_damping[i] : 0.0;
    kp_[i] = config.kp[i];
    kd_[i] = config.kd[i];
  }
  // The RK4 integrator treats damping explicitly, so only Euler needs the h·B term.
  scratch_.reset(mj_makeData(m));
  if (!scratch_) throw std::runtime_error("InverseDynamicsController: mj_makeData failed");
}

const ControllerOutput& InverseDynamicsController::Compute(const JointVector& q, const JointVector& qd,
                                                           const JointVector& q_des, const JointVector& qd_des,
                                                           const JointVector& qdd_des) {
  constexpr int n = kinematics::kWamDof;
  mjData* d = scratch_.get();
  out_.acceleration_command = qdd_des + kp_.cwiseProduct(q_des - q) + kd_.cwiseProduct(qd_des - qd);
  for (int i = 0; i < n; ++i) {
    d->qpos[i] = q[i];
    d->qvel[i] = qd[i];
  }
  // Position and velocity stages once (they also factor M), then the acceleration stage of ID.
  mj_fwdPosition(model_, d);
  mj_fwdVelocity(model_, d);
  damping_force_ = implicit_damping_.cwiseProduct(out_.acceleration_command);
  mj_solveM(model_, d, out_.explicit_acceleration.data(), damping_force_.data(), 1);
  out_.explicit_acceleration += out_.acceleration_command;
  const mjtNum* tau_id;
  if (d->nefc == 0) {
    // No constraint row (no Coulomb friction, no limit touched): ID is M a_f + bias − passive,
    // with everything but the product already computed above; saves a second RNE pass.
    mj_mulM(model_, d, tau_id_.data(), out_.explicit_acceleration.data());
    for (int i = 0; i < n; ++i) tau_id_[i] += d->qfrc_bias[i] - d->qfrc_passive[i];
    tau_id = tau_id_.data();
  } else {
    for (int i = 0; i < n; ++i) d->qacc[i] = out_.explicit_acceleration[i];
    mj_inverseSkip(model_, d, mjSTAGE_VEL, 1);
    tau_id = d->qfrc_inverse;
  }
  out_.any_saturated = false;
  for (int i = 0; i < n; ++i) {
    const double tau = tau_id[i];
    out_.torque_unsaturated[i] = tau;
    const double lim = tau_max_[i];
    out_.torque[i] = tau > lim ? lim : (tau < -lim ? -lim : tau);
    out_.saturated[i] = tau > lim || tau < -lim;
    out_.any_saturated |= out_.saturated[i];
  }
  return out_;
}

}  // namespace ttbot::control
