#include "models/ball_contact.h"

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

}  // namespace ttbot::models
