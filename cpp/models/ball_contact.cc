#include "models/ball_contact.h"

#include "models/ball_flight.h"  // CrossMatrix

namespace ttbot::models {

ContactResult ApplyBallContact(const ContactSurface& surface, double mass, double radius,
                               BallState* s) {
  ContactResult out;
  const Eigen::Vector3d& n = surface.normal;
  const Eigen::Vector3d lever = -radius * n;  // centre → contact point
  const Eigen::Vector3d u = s->vel + s->spin.cross(lever) - surface.point_velocity;
  const double u_n = n.dot(u);
  if (u_n >= 0.0) return out;
  const Eigen::Vector3d u_t = u - u_n * n;

  const double j_n = -(1.0 + surface.restitution) * mass * u_n;
  Eigen::Vector3d j_t = -0.4 * mass * u_t;  // rolling impulse, (2/5) m for a thin shell
  const double j_t_norm = j_t.norm();
  const double j_t_max = surface.friction * j_n;
  if (j_t_norm > j_t_max) {
    j_t *= j_t_max / j_t_norm;
    out.sliding = true;
  }
  const double inertia = (2.0 / 3.0) * mass * radius * radius;
  s->vel += (j_n * n + j_t) / mass;
  s->spin += lever.cross(j_t) / inertia;

  out.applied = true;
  out.normal_speed_in = -u_n;
  out.normal_impulse = j_n;
  out.tangential_impulse = j_t.norm();
  return out;
}

Eigen::Matrix<double, 6, 6> BallContactJacobian(const ContactSurface& surface, double radius,
                                                const BallState& before, const ContactResult& result) {
  using Mat36 = Eigen::Matrix<double, 3, 6>;
  Eigen::Matrix<double, 6, 6> jac = Eigen::Matrix<double, 6, 6>::Identity();
  if (!result.applied) return jac;
  const Eigen::Vector3d& n = surface.normal;
  const double e = surface.restitution;
  // The slip of ApplyBallContact and U = ∂u_t/∂(v, ω) = P (I, r [n]ₓ).
  const Eigen::Vector3d lever = -radius * n;
  const Eigen::Vector3d u = before.vel + before.spin.cross(lever) - surface.point_velocity;
  const double u_n = n.dot(u);
  const Eigen::Vector3d u_t = u - u_n * n;
  const Eigen::Matrix3d P = Eigen::Matrix3d::Identity() - n * n.transpose();
  Mat36 U;
  U.leftCols<3>() = P;
  U.rightCols<3>() = radius * (P * CrossMatrix(n));
  // dj = ∂jt/∂(v, ω), jt = J_t / m.
  Mat36 dj;
  if (!result.sliding) {
    dj = -0.4 * U;  // jt = −(2/5) u_t
  } else {
    // jt = μ (1 + e) u_n û_t.
    const double un = u_t.norm();
    const Eigen::Vector3d uh = u_t / un;
    const double mu1e = surface.friction * (1.0 + e);
    dj = (mu1e * u_n / un) * (Eigen::Matrix3d::Identity() - uh * uh.transpose()) * U;
    dj.leftCols<3>() += mu1e * uh * n.transpose();  // û_t ∂u_n/∂v
  }
  jac.topRows<3>() = dj;                                   // v' = v − (1 + e) u_n n + jt
  jac.topLeftCorner<3, 3>() += P - e * n * n.transpose();
  jac.bottomRows<3>() -= (1.5 / radius) * CrossMatrix(n) * dj;  // ω' = ω − 3/(2r) n × jt
  return jac;
}

}  // namespace ttbot::models
