#pragma once
// The Barrett WAM (7-DoF) as the simulated arm and the controller's model both know it: where
// it hangs, its limits, inertial parameters, joint friction, the racket on its flange and its
// awaiting pose. Kinematics: kinematics/wam_dh.h.
//
// Mount. The MPI table tennis WAM hung from the ceiling (Mülling et al.); we do the same: the
// base frame (DH frame 0; its origin is the shoulder centre since d1 = d2 = 0) is at
// (−2.0, 0, 1.4), 0.63 m behind the table end, z pointing down (roll = π); the base housing
// extends 0.35 m above it to the ceiling frame. Checked by damped least-squares IK on a grid of
// x ∈ {−1.8, −1.7, −1.6}, y ∈ {−0.75 … 0.75}, z ∈ {0.85, 1.05, 1.3} with the blade normal
// exactly +x: all 63 points are reachable within the joint limits. Shoulders at z = 1.5 / 1.6 /
// 1.7 lose the two low outer corners / 4 / 12 points, an upright mount at (−2.3, 0, 1.0) loses
// 6 (outer points). Hanging also keeps the arm above the table and the floor free.
//
// Inertial parameters: Barrett Technology, "WAM Inertial Specifications" (AC-02), numbers as
// transcribed in public code: libbarrett config/wam7w.conf (links 1–3, identical) and a
// WAM_SPEC_H simulation header citing "WAM_MassParams_AA-00" (links 4–7 with the 2.4007 kg
// elbow + wrist-base link). Centre of mass and inertia at the centre of mass are in DH frame i
// (the frame attached to link i at its distal joint, z along joint i+1), as in the spec. Masses
// are the PHYSICS.md values (the spec lists link 4 as 2.40016804 kg, PHYSICS.md 2.4007 kg; we
// follow PHYSICS.md). Rotor inertias reflected through the transmissions (same header,
// "motor inertias", added there to the axis of joint i) are MuJoCo armature.

#include <array>
#include <stdexcept>
#include <string>

#include "common/serialize.h"
#include "models/pose.h"
#include "models/wam_dh_table.h"

namespace ttbot::models {

/// Mass, centre of mass and inertia (at the centre of mass) of one link, in its DH frame.
struct LinkInertia {
  double mass = 1.0;                               ///< [kg]
  std::array<double, 3> com = {0.0, 0.0, 0.0};     ///< in DH frame i [m]
  /// Ixx, Iyy, Izz, Ixy, Ixz, Iyz of the inertia tensor at the centre of mass, axes of DH frame i
  /// [kg m²] (tensor entries: off-diagonals carry their sign as in the spec's matrix).
  std::array<double, 6> inertia = {1e-4, 1e-4, 1e-4, 0.0, 0.0, 0.0};

  template <class A> void Serialize(A* a) {
    using common::Limits;
    a->Visit("mass", &mass, "link mass [kg]", Limits::Positive());
    a->Visit("com", &com, "centre of mass in DH frame i [m]", Limits::Range(-1.0, 1.0));
    a->Visit("inertia", &inertia, "Ixx Iyy Izz Ixy Ixz Iyz at the centre of mass, DH frame i axes [kg m^2]",
             Limits::Range(-1.0, 1.0));
  }
};

struct WamConfig {
  static constexpr int kDof = kWamDof;
  using Joints = std::array<double, kDof>;

  std::array<double, 3> base_position = {-2.0, 0.0, 1.4};  ///< origin of DH frame 0 in the world [m]
  std::array<double, 3> base_rpy = {M_PI, 0.0, 0.0};       ///< roll, pitch, yaw [rad] (models::RotationFromRpy)

  Joints joint_lower = {-2.6, -2.0, -2.8, -0.9, -4.76, -1.6, -3.0};  ///< PHYSICS.md [rad]
  Joints joint_upper = {2.6, 2.0, 2.8, 3.1, 1.24, 1.6, 3.0};         ///< PHYSICS.md [rad]
  Joints torque_limit = {60.0, 60.0, 45.0, 30.0, 10.0, 10.0, 10.0};  ///< peak motor torque [N m]
  Joints velocity_limit = {10, 10, 10, 10, 10, 10, 10};              ///< planners' limit [rad/s]
  Joints acceleration_limit = {200, 200, 200, 200, 200, 200, 200};  ///< planners' limit [rad/s²]

  /// Viscous and Coulomb joint friction. The viscous values are those of a public WAM
  /// simulation header (0.1 N m s/rad on the shoulder and elbow, half on the wrist). The same
  /// header gives Coulomb friction 0.25 N m (shoulder/elbow) and 0.125 N m (wrist); it is off by
  /// default because in MuJoCo 2.2.2 every frictionloss adds a constraint solve to each physics
  /// step and control tick, which costs ~40 % of the fast clock's speed (x110 instead of x188 real
  /// time); set `frictionloss` to those values to simulate it (the controller handles both).
  Joints damping = {0.1, 0.1, 0.1, 0.1, 0.05, 0.05, 0.05};  ///< [N m s/rad]
  Joints frictionloss = {0, 0, 0, 0, 0, 0, 0};              ///< [N m]
  /// Reflected rotor inertia per joint [kg m²] (see the header comment).
  Joints armature = {0.20518962, 0.18885672, 0.18885672, 0.03462804, 0.00322537, 0.00322537, 0.00031753};

  std::array<LinkInertia, kDof> links = {{
      {10.768, {-0.00443422, 0.12189039, -0.00066489},
       {0.13488033, 0.11328369, 0.09046330, -0.00213041, -0.00012485, 0.00068555}},
      {3.8749, {-0.00236983, 0.03105614, 0.01542114},
       {0.02140958, 0.01377875, 0.01558906, 0.00027172, 0.00002461, -0.00181920}},
      {1.8023, {-0.03825858, 0.20750770, 0.00003309},
       {0.05911077, 0.00324550, 0.05927043, -0.00249612, 0.00000738, -0.00001767}},
      {2.4007, {0.00498512, -0.00022942, 0.13271662},
       {0.01491672, 0.01482922, 0.00294463, 0.00001741, -0.00150604, -0.00002109}},
      {0.12376, {0.00008921, 0.00511217, 0.00435824},
       {0.00005029, 0.00007582, 0.00006270, 0.00000020, -0.00000005, -0.00000359}},
      {0.41797, {-0.00012262, -0.01703194, 0.02468336},
       {0.00055516, 0.00024367, 0.00045358, 0.00000061, -0.00000074, -0.00004590}},
      {0.068648, {-0.00007974, 0.00016313, -0.00323552},
       {0.00003773, 0.00003806, 0.00007408, -0.00000019, 0.0, 0.0}},
  }};

  /// Racket mount: pose of the blade-centre frame (z = blade normal) in the flange frame (DH
  /// frame 7). The handle runs along the flange z axis; the blade centre sits 0.17 m out (a
  /// ~0.1 m handle plus the blade radius), its normal along the flange x axis (pitch = π/2).
  std::array<double, 3> racket_offset = {0.0, 0.0, 0.17};   ///< [m]
  std::array<double, 3> racket_rpy = {0.0, M_PI / 2, 0.0};  ///< [rad]

  /// Awaiting pose: blade centre ≈ (−1.55, 0, 1.00), 0.45 m in front of the shoulder, 0.18 m
  /// behind the table end and 0.24 m above the table's height, normal +x (facing the opponent),
  /// handle horizontal towards −y (forehand side); every joint ≥ 0.63 rad from its limits.
  /// (IK with the normal constrained puts a blade *over* the table only with J6 within 0.2 rad
  /// of its limit, a poor place to start a stroke from.)
  Joints awaiting_q = {1.9647, -1.031, -1.2613, 1.8611, -2.333, -0.7654, -0.074};

  JointVector awaiting() const { return JointVector(awaiting_q.data()); }
  Eigen::Isometry3d base() const {
    return PoseFromPositionRpy(Eigen::Vector3d(base_position.data()), base_rpy[0], base_rpy[1], base_rpy[2]);
  }
  /// Flange (DH frame 7) -> blade centre.
  Eigen::Isometry3d tool() const {
    return PoseFromPositionRpy(Eigen::Vector3d(racket_offset.data()), racket_rpy[0], racket_rpy[1], racket_rpy[2]);
  }

  /// Cross-field invariants that Limits cannot express. Throws std::invalid_argument.
  void Check() const {
    for (int i = 0; i < kDof; ++i) {
      const std::string j = "[" + std::to_string(i) + "] (joint " + std::to_string(i + 1) + ")";
      if (!(joint_lower[i] < joint_upper[i])) throw std::invalid_argument("joint_lower" + j + " >= joint_upper" + j);
      if (awaiting_q[i] < joint_lower[i] || awaiting_q[i] > joint_upper[i])
        throw std::invalid_argument("awaiting_q" + j + " is outside [joint_lower, joint_upper]");
    }
  }

  template <class A> void Serialize(A* a) {
    using common::Limits;
    a->Visit("base_position", &base_position, "origin of DH frame 0 (shoulder centre) in the world [m]", Limits::Range(-5, 5));
    a->Visit("base_rpy", &base_rpy, "roll, pitch, yaw of the base, R = Rz(yaw) Ry(pitch) Rx(roll) [rad]", Limits::Range(-7, 7));
    a->Visit("joint_lower", &joint_lower, "lower joint limits [rad]", Limits::Range(-7, 7));
    a->Visit("joint_upper", &joint_upper, "upper joint limits [rad]", Limits::Range(-7, 7));
    a->Visit("torque_limit", &torque_limit, "peak motor torque per joint [N m]", Limits::Positive());
    a->Visit("velocity_limit", &velocity_limit, "joint velocity limit for planners [rad/s]", Limits::Positive());
    a->Visit("acceleration_limit", &acceleration_limit, "joint acceleration limit for planners [rad/s^2]", Limits::Positive());
    a->Visit("damping", &damping, "viscous joint friction [N m s/rad]", Limits::AtLeast(0));
    a->Visit("frictionloss", &frictionloss, "Coulomb joint friction [N m]", Limits::AtLeast(0));
    a->Visit("armature", &armature, "reflected rotor inertia [kg m^2]", Limits::AtLeast(0));
    a->Visit("links", &links, "inertial parameters of links 1..7 (Barrett spec)");
    a->Visit("racket_offset", &racket_offset, "blade centre in the flange frame [m]", Limits::Range(-0.5, 0.5));
    a->Visit("racket_rpy", &racket_rpy, "blade frame orientation in the flange frame, roll pitch yaw [rad]", Limits::Range(-7, 7));
    a->Visit("awaiting_q", &awaiting_q, "joint angles of the awaiting pose [rad]", Limits::Range(-7, 7));
  }
};

}  // namespace ttbot::models
