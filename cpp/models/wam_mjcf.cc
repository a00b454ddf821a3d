#include "models/wam_mjcf.h"

#include <cstdio>
#include <sstream>
#include <stdexcept>

#include "models/wam_dh_table.h"

namespace ttbot::models {
namespace {

using Eigen::Isometry3d;
using Eigen::Matrix3d;
using Eigen::Vector3d;

// Link i (1-based) of the WAM, nested in link i-1; returns the indentation for the next one.
void WriteWamLink(const WamConfig& w, int i, bool geoms, std::ostringstream& x, const std::string& ind) {
  const Isometry3d parent_fixed =
      i == 1 ? Isometry3d::Identity() : DhFixedPart(kWamDhTable[i - 2]);
  const Isometry3d fixed = DhFixedPart(kWamDhTable[i - 1]);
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
  x << ind << "<body name=\"wam_link" << i << "\" " << MjcfPosQuat(parent_fixed) << ">\n"
    << ind << "  <inertial pos=\"" << MjcfVector(com) << "\" mass=\"" << MjcfNumber(li.mass) << "\" fullinertia=\"" << MjcfNumber(ib(0, 0))
    << " " << MjcfNumber(ib(1, 1)) << " " << MjcfNumber(ib(2, 2)) << " " << MjcfNumber(ib(0, 1)) << " " << MjcfNumber(ib(0, 2)) << " "
    << MjcfNumber(ib(1, 2)) << "\"/>\n"
    << ind << "  <joint name=\"j" << i << "\" type=\"hinge\" pos=\"0 0 0\" axis=\"0 0 1\" limited=\"true\" range=\""
    << MjcfNumber(w.joint_lower[j]) << " " << MjcfNumber(w.joint_upper[j]) << "\" damping=\"" << MjcfNumber(w.damping[j])
    << "\" frictionloss=\"" << MjcfNumber(w.frictionloss[j]) << "\" armature=\"" << MjcfNumber(w.armature[j]) << "\"/>\n";
  if (!geoms) return;
  if (fixed.translation().norm() > 1e-9)
    x << ind << "  <geom type=\"capsule\" size=\"" << MjcfNumber(radius) << "\" fromto=\"0 0 0 " << MjcfVector(fixed.translation())
      << "\" rgba=\"0.75 0.75 0.78 1\"/>\n";
  else
    x << ind << "  <geom type=\"sphere\" size=\"" << MjcfNumber(radius) << "\" rgba=\"0.75 0.75 0.78 1\"/>\n";
}

}  // namespace

// 17 significant digits round-trip a double exactly: the compiled model then carries the DH
// numbers bit for bit.
std::string MjcfNumber(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.17g", v);
  return buf;
}
std::string MjcfVector(const Vector3d& v) { return MjcfNumber(v.x()) + " " + MjcfNumber(v.y()) + " " + MjcfNumber(v.z()); }
std::string MjcfPosQuat(const Isometry3d& t) {
  const Eigen::Quaterniond q(t.linear());
  return "pos=\"" + MjcfVector(t.translation()) + "\" quat=\"" + MjcfNumber(q.w()) + " " + MjcfNumber(q.x()) + " " + MjcfNumber(q.y()) + " " +
         MjcfNumber(q.z()) + "\"";
}

void WriteRacketGeoms(const RacketGeometry& g, const std::string& name, const char* rgba, std::ostringstream& x,
            const std::string& ind) {
  x << ind << "<geom name=\"" << name << "_blade\" type=\"cylinder\" size=\"" << MjcfNumber(g.radius) << " "
    << MjcfNumber(g.half_thickness) << "\" rgba=\"" << rgba << "\"/>\n"
    << ind << "<site name=\"" << name << "_centre\" size=\"0.005\"/>\n";
}

// Compiler and options shared by the scene and the arm-only model (see the header for why).
void WriteMjcfHeader(const char* model, double timestep, std::ostringstream& x) {
  x << "<mujoco model=\"" << model << "\">\n"
    << "  <compiler angle=\"radian\" inertiafromgeom=\"false\"/>\n"
    << "  <option timestep=\"" << MjcfNumber(timestep) << "\" integrator=\"Euler\" gravity=\"0 0 -9.81\">\n"
    << "    <flag contact=\"disable\"/>\n"
    << "  </option>\n";
}

void WriteWamMotors(const WamConfig& wam, std::ostringstream& x) {
  for (int i = 0; i < WamConfig::kDof; ++i)
    x << "    <motor name=\"m" << i + 1 << "\" joint=\"j" << i + 1 << "\" gear=\"1\" ctrllimited=\"true\" ctrlrange=\""
      << MjcfNumber(-wam.torque_limit[i]) << " " << MjcfNumber(wam.torque_limit[i]) << "\"/>\n";
}

// The WAM from its base to the racket (bodies, inertials, joints); visual geoms optional.
void WriteWamChain(const RacketGeometry& racket, const WamConfig& wam, bool geoms, std::ostringstream& x) {
  x << "    <body name=\"wam_base\" " << MjcfPosQuat(wam.base()) << ">\n";
  if (geoms)
    x << "      <geom name=\"wam_base_housing\" type=\"capsule\" size=\"0.09\" fromto=\"0 0 -0.1 0 0 -0.346\" "
       "rgba=\"0.3 0.3 0.32 1\"/>\n";
  std::string ind = "      ";
  for (int i = 1; i <= WamConfig::kDof; ++i) {
    WriteWamLink(wam, i, geoms, x, ind);
    ind += "  ";
  }
  const Isometry3d tool = wam.tool();
  const Vector3d handle_end = tool.translation() - racket.radius * tool.translation().normalized();
  x << ind << "<body name=\"wam_flange\" " << MjcfPosQuat(DhFixedPart(kWamDhTable[6])) << ">\n";
  if (geoms && tool.translation().norm() > racket.radius)
    x << ind << "  <geom name=\"racket_handle\" type=\"capsule\" size=\"0.013\" fromto=\"0 0 0 " << MjcfVector(handle_end)
      << "\" rgba=\"0.55 0.35 0.2 1\"/>\n";
  // The racket's mass sits at the blade centre, as a thin disc (normal = local z).
  const double m = racket.mass, r2 = racket.radius * racket.radius;
  x << ind << "  <body name=\"racket\" " << MjcfPosQuat(tool) << ">\n"
    << ind << "    <inertial pos=\"0 0 0\" mass=\"" << MjcfNumber(m) << "\" diaginertia=\"" << MjcfNumber(0.25 * m * r2) << " "
    << MjcfNumber(0.25 * m * r2) << " " << MjcfNumber(0.5 * m * r2) << "\"/>\n";
  if (geoms)
    WriteRacketGeoms(racket, "racket", "0.8 0.1 0.1 1", x, ind + "    ");
  else
    x << ind << "    <site name=\"racket_centre\" size=\"0.005\"/>\n";
  x << ind << "  </body>\n" << ind << "</body>\n";
  for (int i = WamConfig::kDof; i >= 1; --i) {
    ind.resize(ind.size() - 2);
    x << ind << "</body>\n";
  }
  x << "    </body>\n";
}


std::string BuildArmDynamicsMjcf(const RacketGeometry& racket, const WamConfig& wam, double timestep) {
  wam.Check();
  if (!(timestep > 0.0)) throw std::invalid_argument("BuildArmDynamicsMjcf: timestep must be > 0");
  std::ostringstream x;
  WriteMjcfHeader("ttbot_wam_dynamics", timestep, x);
  x << "  <worldbody>\n";
  WriteWamChain(racket, wam, /*geoms=*/false, x);
  x << "  </worldbody>\n  <actuator>\n";
  WriteWamMotors(wam, x);
  x << "  </actuator>\n</mujoco>\n";
  return x.str();
}

}  // namespace ttbot::models
