#include "sim/imaging/opponent_figure.h"

#include <algorithm>
#include <cmath>

namespace ttbot::sim {

OpponentFigure PoseOpponentFigure(const sim::RacketState& racket, const models::RacketGeometry& geometry,
                                  const OpponentFigureConfig& c) {
  OpponentFigure f;
  f.torso_radius = c.torso_radius;
  f.head_radius = c.head_radius;
  f.arm_radius = c.arm_radius;
  const Eigen::Vector3d& p = racket.center;
  f.hip = Eigen::Vector3d(std::max(p.x() + c.stand_behind, c.stand_min_x), p.y() + c.side_offset, c.hip_height);
  f.neck = f.hip + Eigen::Vector3d(0, 0, c.torso_length);
  f.head = f.neck + Eigen::Vector3d(0, 0, 0.6 * c.head_radius + c.head_radius);
  f.shoulder = f.neck + Eigen::Vector3d(0, c.shoulder_width, -0.05);

  // Handle: in the blade plane, from the rim towards the shoulder.
  Eigen::Vector3d n = racket.normal.normalized();
  Eigen::Vector3d d = f.shoulder - p;
  d -= d.dot(n) * n;
  if (d.norm() < 1e-9) d = n.unitOrthogonal();
  d.normalize();
  f.handle_root = p + geometry.radius * d;
  Eigen::Vector3d hand = f.handle_root + c.handle_length * d;

  // Two-link arm shoulder → elbow → hand; an unreachable hand is pulled in along the line.
  Eigen::Vector3d s2h = hand - f.shoulder;
  double L = s2h.norm();
  const double reach = c.upper_arm + c.forearm;
  const double shortest = std::abs(c.upper_arm - c.forearm) + 1e-6;
  if (L > reach - 1e-6) L = reach - 1e-6;
  if (L < shortest) L = shortest;
  const Eigen::Vector3d axis = s2h.norm() > 1e-9 ? Eigen::Vector3d(s2h.normalized()) : Eigen::Vector3d(-1, 0, 0);
  f.hand = f.shoulder + L * axis;
  // Elbow: distance a along the axis, radius h around it, towards "down and outwards".
  const double a = (c.upper_arm * c.upper_arm - c.forearm * c.forearm + L * L) / (2 * L);
  const double h = std::sqrt(std::max(0.0, c.upper_arm * c.upper_arm - a * a));
  Eigen::Vector3d pole(0, 0.5, -1.0);
  pole -= pole.dot(axis) * axis;
  if (pole.norm() < 1e-9) pole = axis.unitOrthogonal();
  f.elbow = f.shoulder + a * axis + h * pole.normalized();
  return f;
}

}  // namespace ttbot::sim
