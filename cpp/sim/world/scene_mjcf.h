#pragma once
// MJCF text of the whole simulated world:
//
//   floor · ITTF table (top; legs decorative) · net (thin box at x = 0)
//   wam_base (fixed at WamConfig's mount) -> wam_link1 .. wam_link7 -> wam_flange -> racket
//   ball (mocap sphere) · opponent_racket (mocap disc) · cameras of the CameraRig
//
// The WAM's bodies are written by models/wam_mjcf.h (shared with the controller's model) and
// follow the DH table (models/wam_dh_table.h) exactly: body wam_link{i} has the pos/quat
// of the fixed part F_{i-1} = Trans_z(d) Trans_x(a) Rot_x(α) of row i-1 (F_0 = identity) and a
// hinge j{i} about its local z at its origin, so
//   world_T(wam_link{i}) = world_T_{i-1} · Rot_z(q_i),   world_T(wam_flange) = world_T_7
//   world_T(site racket_centre) = world_T_7 · WamConfig::tool()   (z = blade normal)
// Numbers are printed with 17 significant digits so MuJoCo's frames equal DH FK to ~1e-15.
// Link inertials (mass, com, full inertia) are the spec's, mapped from DH frame i into body i by
// F_i. Geoms are visual only: contype = conaffinity = 0, zero density.
//
// Names: bodies wam_base, wam_link1..7, wam_flange, racket, ball, opponent_racket; sites
// racket_centre, opponent_racket_centre; joints j1..j7; motors m1..m7; cameras from the rig.
//
// Options: Euler integrator, timestep as given, gravity −9.81 z, contacts disabled. Contacts are
// off because the ball's contact physics (table, net, both rackets) is computed by our own ball
// model, and arm-table collisions are the planner's job; MuJoCo contacts would only add solver
// cost and a second, inconsistent, bounce. Joint limits and Coulomb friction stay on (they are
// constraints too, but not contacts).

#include <string>

#include "models/racket_geometry.h"
#include "models/table.h"
#include "models/wam_config.h"
#include "models/wam_mjcf.h"
#include "sim/shared_models.h"
#include "sim/world/camera_rig.h"

namespace ttbot::sim {

constexpr double kBallRadius = 0.020;  ///< PHYSICS.md (40 mm ball) [m]

/// Builds the scene. Throws std::invalid_argument if wam.Check() fails or timestep <= 0.
std::string BuildSceneMjcf(const TableConfig& table, const RacketGeometry& racket, const WamConfig& wam,
                           const CameraRig& cameras, double timestep = 0.001);

/// All defaults.
std::string BuildDefaultSceneMjcf(double timestep = 0.001);

}  // namespace ttbot::sim
