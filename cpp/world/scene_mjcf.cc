#include "world/scene_mjcf.h"

#include <cstdio>
#include <sstream>
#include <stdexcept>

#include "kinematics/wam_dh.h"

namespace ttbot::world {
namespace {

using Eigen::Isometry3d;
using Eigen::Matrix3d;
using Eigen::Vector3d;

// 17 significant digits round-trip a double exactly: the compiled model then carries the DH
// numbers bit for bit.
std::string Num(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.17g", v);
  return buf;
}
std::string Vec(const Vector3d& v) { return Num(v.x()) + " " + Num(v.y()) + " " + Num(v.z()); }
std::string PosQuat(const Isometry3d& t) {
  const Eigen::Quaterniond q(t.linear());
  return "pos=\"" + Vec(t.translation()) + "\" quat=\"" + Num(q.w()) + " " + Num(q.x()) + " " + Num(q.y()) + " " +
         Num(q.z()) + "\"";
}

void Table(const TableConfig& t, std::ostringstream& x) {
  const double top_z = t.height - 0.5 * t.thickness;
  x << "    <body name=\"table\">\n"
    << "      <geom name=\"table_top\" type=\"box\" pos=\"0 0 " << Num(top_z) << "\" size=\"" << Num(t.half_length())
    << " " << Num(t.half_width()) << " " << Num(0.5 * t.thickness) << "\" rgba=\"0.05 0.2 0.45 1\"/>\n";
  const double leg_h = t.height - t.thickness;
  int k = 0;
  for (double sx : {-1.0, 1.0})
    for (double sy : {-1.0, 1.0})
      x << "      <geom name=\"table_leg" << k++ << "\" type=\"box\" pos=\"" << Num(sx * (t.half_length() - 0.25)) << " "
        << Num(sy * (t.half_width() - 0.1)) << " " << Num(0.5 * leg_h) << "\" size=\"0.025 0.025 " << Num(0.5 * leg_h)
        << "\" rgba=\"0.2 0.2 0.2 1\"/>\n";
  x << "      <geom name=\"net\" type=\"box\" pos=\"0 0 " << Num(t.height + 0.5 * t.net_height) << "\" size=\""
    << Num(0.5 * t.net_thickness) << " " << Num(t.net_half_width()) << " " << Num(0.5 * t.net_height)
    << "\" rgba=\"0.9 0.9 0.9 0.6\"/>\n"
    << "    </body>\n";
}

// Link i (1-based) of the WAM, nested in link i-1; returns the indentation for the next one.
void WamLink(const WamConfig& w, int i, bool geoms, std::ostringstream& x, const std::string& ind) {
  const Isometry3d parent_fixed =
      i == 1 ? Isometry3d::Identity() : kinematics::DhFixedPart(kinematics::kWamDhTable[i - 2]);
  const Isometry3d fixed = kinematics::DhFixedPart(kinematics::kWamDhTable[i - 1]);
  const LinkInertia& li = w.links[i - 1];
  // Body i is frame i-1 turned by q_i; DH frame i = body i · F_i, so map the spec's data by F_i.
  const Matrix3d r = fixed.linear();
  const Vector3d com = fixed * Vector3d(li.com.data());
  Matrix3d inertia;
  inertia << li.inertia[0], li.inertia[3], li.inertia[4],  //
      li.inertia[3], li.inertia[1], li.inertia[5],          //
      li.inertia[4], li.inertia[5], li.inertia[2];
  const Matrix3d ib = r * inertia * r.transpose();
  const int j = i - 1;
  const double radius = i <= 3 ? 0.06 : (i == 4 ? 0.05 : 0.04);
  x << ind << "<body name=\"wam_link" << i << "\" " << PosQuat(parent_fixed) << ">\n"
    << ind << "  <inertial pos=\"" << Vec(com) << "\" mass=\"" << Num(li.mass) << "\" fullinertia=\"" << Num(ib(0, 0))
    << " " << Num(ib(1, 1)) << " " << Num(ib(2, 2)) << " " << Num(ib(0, 1)) << " " << Num(ib(0, 2)) << " "
    << Num(ib(1, 2)) << "\"/>\n"
    << ind << "  <joint name=\"j" << i << "\" type=\"hinge\" pos=\"0 0 0\" axis=\"0 0 1\" limited=\"true\" range=\""
    << Num(w.joint_lower[j]) << " " << Num(w.joint_upper[j]) << "\" damping=\"" << Num(w.damping[j])
    << "\" frictionloss=\"" << Num(w.frictionloss[j]) << "\" armature=\"" << Num(w.armature[j]) << "\"/>\n";
  if (!geoms) return;
  if (fixed.translation().norm() > 1e-9)
    x << ind << "  <geom type=\"capsule\" size=\"" << Num(radius) << "\" fromto=\"0 0 0 " << Vec(fixed.translation())
      << "\" rgba=\"0.75 0.75 0.78 1\"/>\n";
  else
    x << ind << "  <geom type=\"sphere\" size=\"" << Num(radius) << "\" rgba=\"0.75 0.75 0.78 1\"/>\n";
}

void Racket(const RacketGeometry& g, const std::string& name, const char* rgba, std::ostringstream& x,
            const std::string& ind) {
  x << ind << "<geom name=\"" << name << "_blade\" type=\"cylinder\" size=\"" << Num(g.radius) << " "
    << Num(g.half_thickness) << "\" rgba=\"" << rgba << "\"/>\n"
    << ind << "<site name=\"" << name << "_centre\" size=\"0.005\"/>\n";
}

void Camera(const CameraConfig& c, std::ostringstream& x) {
  const Vector3d p(c.position.data()), t(c.target.data());
  const Vector3d f = (t - p).normalized();
  Vector3d right = f.cross(Vector3d::UnitZ());
  if (right.norm() < 1e-6) right = f.cross(Vector3d::UnitY());  // looking straight up or down
  right.normalize();
  const Vector3d up = right.cross(f);  // MuJoCo cameras look along −z with y up
  x << "    <camera name=\"" << c.name << "\" pos=\"" << Vec(p) << "\" xyaxes=\"" << Vec(right) << " " << Vec(up)
    << "\" fovy=\"" << Num(c.fovy_deg) << "\"/>\n";
}

// Compiler and options shared by the scene and the arm-only model (see the header for why).
void Header(const char* model, double timestep, std::ostringstream& x) {
  x << "<mujoco model=\"" << model << "\">\n"
    << "  <compiler angle=\"radian\" inertiafromgeom=\"false\"/>\n"
    << "  <option timestep=\"" << Num(timestep) << "\" integrator=\"Euler\" gravity=\"0 0 -9.81\">\n"
    << "    <flag contact=\"disable\"/>\n"
    << "  </option>\n";
}

void Motors(const WamConfig& wam, std::ostringstream& x) {
  for (int i = 0; i < WamConfig::kDof; ++i)
    x << "    <motor name=\"m" << i + 1 << "\" joint=\"j" << i + 1 << "\" gear=\"1\" ctrllimited=\"true\" ctrlrange=\""
      << Num(-wam.torque_limit[i]) << " " << Num(wam.torque_limit[i]) << "\"/>\n";
}

// The WAM from its base to the racket (bodies, inertials, joints); visual geoms optional.
void WamChain(const RacketGeometry& racket, const WamConfig& wam, bool geoms, std::ostringstream& x) {
  x << "    <body name=\"wam_base\" " << PosQuat(wam.base()) << ">\n";
  if (geoms)
    x << "      <geom name=\"wam_base_housing\" type=\"capsule\" size=\"0.09\" fromto=\"0 0 -0.1 0 0 -0.346\" "
       "rgba=\"0.3 0.3 0.32 1\"/>\n";
  std::string ind = "      ";
  for (int i = 1; i <= WamConfig::kDof; ++i) {
    WamLink(wam, i, geoms, x, ind);
    ind += "  ";
  }
  const Isometry3d tool = wam.tool();
  const Vector3d handle_end = tool.translation() - racket.radius * tool.translation().normalized();
  x << ind << "<body name=\"wam_flange\" " << PosQuat(kinematics::DhFixedPart(kinematics::kWamDhTable[6])) << ">\n";
  if (geoms && tool.translation().norm() > racket.radius)
    x << ind << "  <geom name=\"racket_handle\" type=\"capsule\" size=\"0.013\" fromto=\"0 0 0 " << Vec(handle_end)
      << "\" rgba=\"0.55 0.35 0.2 1\"/>\n";
  // The racket's mass sits at the blade centre, as a thin disc (normal = local z).
  const double m = racket.mass, r2 = racket.radius * racket.radius;
  x << ind << "  <body name=\"racket\" " << PosQuat(tool) << ">\n"
    << ind << "    <inertial pos=\"0 0 0\" mass=\"" << Num(m) << "\" diaginertia=\"" << Num(0.25 * m * r2) << " "
    << Num(0.25 * m * r2) << " " << Num(0.5 * m * r2) << "\"/>\n";
  if (geoms)
    Racket(racket, "racket", "0.8 0.1 0.1 1", x, ind + "    ");
  else
    x << ind << "    <site name=\"racket_centre\" size=\"0.005\"/>\n";
  x << ind << "  </body>\n" << ind << "</body>\n";
  for (int i = WamConfig::kDof; i >= 1; --i) {
    ind.resize(ind.size() - 2);
    x << ind << "</body>\n";
  }
  x << "    </body>\n";
}

}  // namespace

std::string BuildSceneMjcf(const TableConfig& table, const RacketGeometry& racket, const WamConfig& wam,
                           const CameraRig& cameras, double timestep) {
  wam.Check();
  if (!(timestep > 0.0)) throw std::invalid_argument("BuildSceneMjcf: timestep must be > 0");
  std::ostringstream x;
  Header("ttbot_scene", timestep, x);
  x << "  <visual><global offwidth=\"1280\" offheight=\"960\"/></visual>\n"
    << "  <default><geom contype=\"0\" conaffinity=\"0\"/></default>\n"
    << "  <worldbody>\n"
    << "    <light name=\"ceiling\" pos=\"0 0 4\" dir=\"0 0 -1\" directional=\"true\"/>\n"
    << "    <geom name=\"floor\" type=\"plane\" size=\"6 4 0.1\" rgba=\"0.45 0.4 0.35 1\"/>\n";
  Table(table, x);

  WamChain(racket, wam, /*geoms=*/true, x);

  x << "    <body name=\"ball\" mocap=\"true\" pos=\"0 0 1.2\">\n"
    << "      <geom name=\"ball\" type=\"sphere\" size=\"" << Num(kBallRadius) << "\" rgba=\"1 0.55 0.1 1\"/>\n"
    << "      <site name=\"ball_centre\" size=\"0.003\"/>\n"
    << "    </body>\n"
    // Facing the robot: blade normal along −x (Rot_y(−π/2)).
    << "    <body name=\"opponent_racket\" mocap=\"true\" pos=\"1.8 0 1.0\" quat=\"0.70710678118654757 0 "
       "-0.70710678118654757 0\">\n";
  Racket(racket, "opponent_racket", "0.1 0.1 0.1 1", x, "      ");
  x << "      <geom name=\"opponent_racket_handle\" type=\"capsule\" size=\"0.013\" fromto=\"" << Num(racket.radius)
    << " 0 0 " << Num(racket.radius + 0.1) << " 0 0\" rgba=\"0.55 0.35 0.2 1\"/>\n"
    << "    </body>\n";
  for (const auto& c : cameras.ball_cameras) Camera(c, x);
  for (const auto& c : cameras.opponent_cameras) Camera(c, x);
  x << "  </worldbody>\n  <actuator>\n";
  Motors(wam, x);
  x << "  </actuator>\n</mujoco>\n";
  return x.str();
}

std::string BuildArmDynamicsMjcf(const RacketGeometry& racket, const WamConfig& wam, double timestep) {
  wam.Check();
  if (!(timestep > 0.0)) throw std::invalid_argument("BuildArmDynamicsMjcf: timestep must be > 0");
  std::ostringstream x;
  Header("ttbot_wam_dynamics", timestep, x);
  x << "  <worldbody>\n";
  WamChain(racket, wam, /*geoms=*/false, x);
  x << "  </worldbody>\n  <actuator>\n";
  Motors(wam, x);
  x << "  </actuator>\n</mujoco>\n";
  return x.str();
}

std::string BuildDefaultSceneMjcf(double timestep) {
  return BuildSceneMjcf(TableConfig{}, RacketGeometry{}, WamConfig{}, CameraRig{}, timestep);
}

}  // namespace ttbot::world
