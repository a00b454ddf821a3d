#include "models/ball_flight.h"

namespace ttbot::models {

void FlightStepRk4(const BallCoefficients& c, double dt, BallState* s) {
  const Eigen::Vector3d& w = s->spin;
  const Eigen::Vector3d v1 = s->vel;
  const Eigen::Vector3d a1 = BallAcceleration(v1, w, c);
  const Eigen::Vector3d v2 = v1 + 0.5 * dt * a1;
  const Eigen::Vector3d a2 = BallAcceleration(v2, w, c);
  const Eigen::Vector3d v3 = v1 + 0.5 * dt * a2;
  const Eigen::Vector3d a3 = BallAcceleration(v3, w, c);
  const Eigen::Vector3d v4 = v1 + dt * a3;
  const Eigen::Vector3d a4 = BallAcceleration(v4, w, c);
  s->pos += (dt / 6.0) * (v1 + 2.0 * v2 + 2.0 * v3 + v4);
  s->vel += (dt / 6.0) * (a1 + 2.0 * a2 + 2.0 * a3 + a4);
}

void IntegrateFlight(const BallCoefficients& c, double dt, int n_steps, BallState* state,
                     BallState* trajectory) {
  if (trajectory) trajectory[0] = *state;
  for (int i = 0; i < n_steps; ++i) {
    FlightStepRk4(c, dt, state);
    if (trajectory) trajectory[i + 1] = *state;
  }
}

}  // namespace ttbot::models

namespace ttbot::models {

namespace {

// FlightStepRk4Jacobian for the full model (kMagnus) or the spin-free one.
template <bool kMagnus>
void StepWithJacobian(const BallCoefficients& c, double h, BallState* s, FlightStepJacobian* jac) {
  // The stages of FlightStepRk4 with their derivatives: dv_i = ∂v_i/∂v, da_i = ∂a_i/∂v and
  // (ω columns) dw_i = ∂v_i/∂ω, ea_i = ∂a_i/∂ω = A_i dw_i + B_i.
  const auto acceleration = [&c](const Eigen::Vector3d& v, const Eigen::Vector3d& w, double* speed) {
    if constexpr (kMagnus) return BallAcceleration(v, w, c, speed);
    else return BallAccelerationNoMagnus(v, c, speed);
  };
  BallCoefficients cj = c;  // the Jacobian's coefficients: k_M = 0 skips its Magnus term
  if constexpr (!kMagnus) cj.k_magnus = 0.0;
  const Eigen::Vector3d& w = s->spin;
  double n1, n2, n3, n4;
  const Eigen::Vector3d v1 = s->vel;
  const Eigen::Vector3d a1 = acceleration(v1, w, &n1);
  const Eigen::Vector3d v2 = v1 + 0.5 * h * a1;
  const Eigen::Vector3d a2 = acceleration(v2, w, &n2);
  const Eigen::Vector3d v3 = v1 + 0.5 * h * a2;
  const Eigen::Vector3d a3 = acceleration(v3, w, &n3);
  const Eigen::Vector3d v4 = v1 + h * a3;
  const Eigen::Vector3d a4 = acceleration(v4, w, &n4);
  const Eigen::Matrix3d A1 = BallAccelerationJacobianVel(v1, n1, w, cj);
  const Eigen::Matrix3d A2 = BallAccelerationJacobianVel(v2, n2, w, cj);
  const Eigen::Matrix3d A3 = BallAccelerationJacobianVel(v3, n3, w, cj);
  const Eigen::Matrix3d A4 = BallAccelerationJacobianVel(v4, n4, w, cj);
  const Eigen::Matrix3d I = Eigen::Matrix3d::Identity();
  // ∂/∂v
  const Eigen::Matrix3d& da1 = A1;
  const Eigen::Matrix3d dv2 = I + 0.5 * h * da1;
  const Eigen::Matrix3d da2 = A2 * dv2;
  const Eigen::Matrix3d dv3 = I + 0.5 * h * da2;
  const Eigen::Matrix3d da3 = A3 * dv3;
  const Eigen::Matrix3d dv4 = I + h * da3;
  const Eigen::Matrix3d da4 = A4 * dv4;
  jac->pos_vel = (h / 6.0) * (I + 2.0 * dv2 + 2.0 * dv3 + dv4);
  jac->vel_vel = I + (h / 6.0) * (da1 + 2.0 * da2 + 2.0 * da3 + da4);
  if constexpr (kMagnus) {
    // ∂/∂ω (∂v_1/∂ω = 0)
    const Eigen::Matrix3d ea1 = BallAccelerationJacobianSpin(v1, c);
    const Eigen::Matrix3d ew2 = 0.5 * h * ea1;
    const Eigen::Matrix3d ea2 = A2 * ew2 + BallAccelerationJacobianSpin(v2, c);
    const Eigen::Matrix3d ew3 = 0.5 * h * ea2;
    const Eigen::Matrix3d ea3 = A3 * ew3 + BallAccelerationJacobianSpin(v3, c);
    const Eigen::Matrix3d ew4 = h * ea3;
    const Eigen::Matrix3d ea4 = A4 * ew4 + BallAccelerationJacobianSpin(v4, c);
    jac->pos_spin = (h / 6.0) * (2.0 * ew2 + 2.0 * ew3 + ew4);
    jac->vel_spin = (h / 6.0) * (ea1 + 2.0 * ea2 + 2.0 * ea3 + ea4);
  }
  s->pos += (h / 6.0) * (v1 + 2.0 * v2 + 2.0 * v3 + v4);
  s->vel += (h / 6.0) * (a1 + 2.0 * a2 + 2.0 * a3 + a4);
}

}  // namespace

void FlightStepRk4Jacobian(const BallCoefficients& c, double dt, BallState* s, FlightStepJacobian* jac,
                           bool magnus) {
  if (magnus)
    StepWithJacobian<true>(c, dt, s, jac);
  else
    StepWithJacobian<false>(c, dt, s, jac);
}

void FlightStepRk4Tangent(const BallCoefficients& c, double dt, BallState* s, Eigen::Matrix3d* phi_pos,
                          Eigen::Matrix3d* phi_vel) {
  const double h = dt;
  const Eigen::Vector3d& w = s->spin;
  double n1, n2, n3, n4;
  const Eigen::Vector3d v1 = s->vel;
  const Eigen::Vector3d a1 = BallAcceleration(v1, w, c, &n1);
  const Eigen::Vector3d v2 = v1 + 0.5 * h * a1;
  const Eigen::Vector3d a2 = BallAcceleration(v2, w, c, &n2);
  const Eigen::Vector3d v3 = v1 + 0.5 * h * a2;
  const Eigen::Vector3d a3 = BallAcceleration(v3, w, c, &n3);
  const Eigen::Vector3d v4 = v1 + h * a3;
  const Eigen::Vector3d a4 = BallAcceleration(v4, w, c, &n4);
  const Eigen::Matrix3d& p1 = *phi_vel;
  const Eigen::Matrix3d q1 = BallAccelerationJacobianTimes(v1, n1, w, c, p1);
  const Eigen::Matrix3d p2 = *phi_vel + 0.5 * h * q1;
  const Eigen::Matrix3d q2 = BallAccelerationJacobianTimes(v2, n2, w, c, p2);
  const Eigen::Matrix3d p3 = *phi_vel + 0.5 * h * q2;
  const Eigen::Matrix3d q3 = BallAccelerationJacobianTimes(v3, n3, w, c, p3);
  const Eigen::Matrix3d p4 = *phi_vel + h * q3;
  const Eigen::Matrix3d q4 = BallAccelerationJacobianTimes(v4, n4, w, c, p4);
  *phi_pos += (h / 6.0) * (p1 + 2.0 * p2 + 2.0 * p3 + p4);
  *phi_vel += (h / 6.0) * (q1 + 2.0 * q2 + 2.0 * q3 + q4);
  s->pos += (h / 6.0) * (v1 + 2.0 * v2 + 2.0 * v3 + v4);
  s->vel += (h / 6.0) * (a1 + 2.0 * a2 + 2.0 * a3 + a4);
}

}  // namespace ttbot::models
