#include "sim/world/scene_mjcf.h"

#include <sstream>
#include <stdexcept>

#include "models/wam_mjcf.h"
#include "sim/shared_models.h"

namespace ttbot::sim {
namespace {

using models::MjcfNumber;
using models::MjcfVector;
using models::WriteMjcfHeader;
using models::WriteRacketGeoms;
using models::WriteWamChain;
using models::WriteWamMotors;

using Eigen::Isometry3d;
using Eigen::Matrix3d;
using Eigen::Vector3d;

void Table(const TableConfig& t, std::ostringstream& x) {
  const double top_z = t.height - 0.5 * t.thickness;
  x << "    <body name=\"table\">\n"
    << "      <geom name=\"table_top\" type=\"box\" pos=\"0 0 " << MjcfNumber(top_z) << "\" size=\"" << MjcfNumber(t.half_length())
    << " " << MjcfNumber(t.half_width()) << " " << MjcfNumber(0.5 * t.thickness) << "\" rgba=\"0.05 0.2 0.45 1\"/>\n";
  const double leg_h = t.height - t.thickness;
  int k = 0;
  for (double sx : {-1.0, 1.0})
    for (double sy : {-1.0, 1.0})
      x << "      <geom name=\"table_leg" << k++ << "\" type=\"box\" pos=\"" << MjcfNumber(sx * (t.half_length() - 0.25)) << " "
        << MjcfNumber(sy * (t.half_width() - 0.1)) << " " << MjcfNumber(0.5 * leg_h) << "\" size=\"0.025 0.025 " << MjcfNumber(0.5 * leg_h)
        << "\" rgba=\"0.2 0.2 0.2 1\"/>\n";
  x << "      <geom name=\"net\" type=\"box\" pos=\"0 0 " << MjcfNumber(t.height + 0.5 * t.net_height) << "\" size=\""
    << MjcfNumber(0.5 * t.net_thickness) << " " << MjcfNumber(t.net_half_width()) << " " << MjcfNumber(0.5 * t.net_height)
    << "\" rgba=\"0.9 0.9 0.9 0.6\"/>\n"
    << "    </body>\n";
}

void Camera(const CameraConfig& c, std::ostringstream& x) {
  const Vector3d p(c.position.data()), t(c.target.data());
  const Vector3d f = (t - p).normalized();
  Vector3d right = f.cross(Vector3d::UnitZ());
  if (right.norm() < 1e-6) right = f.cross(Vector3d::UnitY());  // looking straight up or down
  right.normalize();
  const Vector3d up = right.cross(f);  // MuJoCo cameras look along −z with y up
  x << "    <camera name=\"" << c.name << "\" pos=\"" << MjcfVector(p) << "\" xyaxes=\"" << MjcfVector(right) << " " << MjcfVector(up)
    << "\" fovy=\"" << MjcfNumber(c.fovy_deg) << "\"/>\n";
}

}  // namespace

std::string BuildSceneMjcf(const TableConfig& table, const RacketGeometry& racket, const WamConfig& wam,
                           const CameraRig& cameras, double timestep) {
  wam.Check();
  if (!(timestep > 0.0)) throw std::invalid_argument("BuildSceneMjcf: timestep must be > 0");
  std::ostringstream x;
  WriteMjcfHeader("ttbot_scene", timestep, x);
  x << "  <visual><global offwidth=\"1280\" offheight=\"960\"/></visual>\n"
    << "  <default><geom contype=\"0\" conaffinity=\"0\"/></default>\n"
    << "  <worldbody>\n"
    << "    <light name=\"ceiling\" pos=\"0 0 4\" dir=\"0 0 -1\" directional=\"true\"/>\n"
    << "    <geom name=\"floor\" type=\"plane\" size=\"6 4 0.1\" rgba=\"0.45 0.4 0.35 1\"/>\n";
  Table(table, x);

  WriteWamChain(racket, wam, /*geoms=*/true, x);

  x << "    <body name=\"ball\" mocap=\"true\" pos=\"0 0 1.2\">\n"
    << "      <geom name=\"ball\" type=\"sphere\" size=\"" << MjcfNumber(kBallRadius) << "\" rgba=\"1 0.55 0.1 1\"/>\n"
    << "      <site name=\"ball_centre\" size=\"0.003\"/>\n"
    << "    </body>\n"
    // Facing the robot: blade normal along −x (Rot_y(−π/2)).
    << "    <body name=\"opponent_racket\" mocap=\"true\" pos=\"1.8 0 1.0\" quat=\"0.70710678118654757 0 "
       "-0.70710678118654757 0\">\n";
  WriteRacketGeoms(racket, "opponent_racket", "0.1 0.1 0.1 1", x, "      ");
  x << "      <geom name=\"opponent_racket_handle\" type=\"capsule\" size=\"0.013\" fromto=\"" << MjcfNumber(racket.radius)
    << " 0 0 " << MjcfNumber(racket.radius + 0.1) << " 0 0\" rgba=\"0.55 0.35 0.2 1\"/>\n"
    << "    </body>\n";
  for (const auto& c : cameras.ball_cameras) Camera(c, x);
  for (const auto& c : cameras.opponent_cameras) Camera(c, x);
  x << "  </worldbody>\n  <actuator>\n";
  WriteWamMotors(wam, x);
  x << "  </actuator>\n</mujoco>\n";
  return x.str();
}

std::string BuildDefaultSceneMjcf(double timestep) {
  return BuildSceneMjcf(TableConfig{}, RacketGeometry{}, WamConfig{}, CameraRig{}, timestep);
}

}  // namespace ttbot::sim
