#pragma once
// MJCF text of the WAM: bodies from its DH table (models/wam_dh_table.h), the spec's inertials,
// joints with limits, damping, friction and armature, and torque-limited motors. Written once
// and used twice: by the controller's own dynamics model of the arm (BuildArmDynamicsMjcf) and
// by the simulated world's scene (sim/world/scene_mjcf.h), which adds visual geoms, the table,
// the ball, the opponent's racket and the cameras around the same chain.
//
// Options (WriteMjcfHeader): Euler integrator, the given timestep, gravity −9.81 z, contacts
// disabled (the ball's contacts are computed by models/ball_contact.h; arm–table clearance is
// the planner's job). Numbers are printed with 17 significant digits, so that MuJoCo's frames
// equal the DH forward kinematics to ~1e-15.

#include <sstream>
#include <string>

#include <Eigen/Geometry>

#include "models/racket_geometry.h"
#include "models/wam_config.h"

namespace ttbot::models {

/// A double printed so that it reads back bit for bit ("%.17g").
std::string MjcfNumber(double v);
std::string MjcfVector(const Eigen::Vector3d& v);
/// pos="…" quat="…" attributes of a rigid transform.
std::string MjcfPosQuat(const Eigen::Isometry3d& t);

/// <mujoco model=…>, compiler and the options above.
void WriteMjcfHeader(const char* model, double timestep, std::ostringstream& x);
/// One motor per joint, ctrlrange = ± the torque limit.
void WriteWamMotors(const WamConfig& wam, std::ostringstream& x);
/// A racket blade (cylinder geom `<name>_blade`) and its centre site `<name>_centre`.
void WriteRacketGeoms(const RacketGeometry& g, const std::string& name, const char* rgba, std::ostringstream& x,
                      const std::string& ind);
/// wam_base -> wam_link1..7 -> wam_flange -> racket (site racket_centre, z = blade normal);
/// visual geoms only when `geoms`.
void WriteWamChain(const RacketGeometry& racket, const WamConfig& wam, bool geoms, std::ostringstream& x);

/// The arm alone, for the controller's own dynamics model: the same bodies, inertials, joints
/// and motors as in the scene, without geoms, table, cameras, ball or opponent, so that its
/// kinematics pass costs only the arm's bodies. Throws std::invalid_argument if wam.Check()
/// fails or timestep <= 0.
std::string BuildArmDynamicsMjcf(const RacketGeometry& racket, const WamConfig& wam, double timestep = 0.001);

}  // namespace ttbot::models
