#pragma once
// The opponent's body as the simulated cameras draw it: a torso and head that follow the racket
// sideways, and a right arm (two segments) whose hand holds the racket's handle. It has no
// physics (the ball only meets the blade); it exists so that images carry a moving arm and body
// in front of the racket cameras and in the ball cameras' views, as a human opponent does.
//
// World frame of world/table.h: the opponent stands at x > 0 facing −x, so its right side is +y.
// The handle leaves the blade's rim in the blade plane, towards the shoulder (a wrist holds a
// racket that way); the elbow is the two-link solution whose elbow points down and outwards.

#include <Eigen/Core>

#include "common/serialize.h"
#include "models/racket_geometry.h"
#include "sim/shared_models.h"
#include "sim/world/world.h"

namespace ttbot::sim {

struct OpponentFigureConfig {
  double stand_behind = 0.45;     ///< hip centre this far behind the racket centre in x [m]
  double stand_min_x = 1.9;       ///< the body stays behind this x [m]
  double side_offset = -0.35;     ///< hip centre y relative to the racket (right-handed) [m]
  double hip_height = 0.95;       ///< [m]
  double torso_length = 0.5;      ///< hip to neck [m]
  double torso_radius = 0.17;     ///< [m]
  double head_radius = 0.11;      ///< [m]
  double shoulder_width = 0.2;    ///< neck to shoulder, sideways [m]
  double upper_arm = 0.30;        ///< shoulder to elbow [m]
  double forearm = 0.28;          ///< elbow to hand [m]
  double arm_radius = 0.045;      ///< [m]
  double handle_length = 0.10;    ///< blade rim to hand [m]

  template <class A> void Serialize(A* a) {
    using common::Limits;
    a->Visit("stand_behind", &stand_behind, "hip centre behind the racket centre along x [m]", Limits::Range(0, 2));
    a->Visit("stand_min_x", &stand_min_x, "the body stays at x beyond this [m]", Limits::Range(0, 5));
    a->Visit("side_offset", &side_offset, "hip centre y relative to the racket centre [m]", Limits::Range(-1, 1));
    a->Visit("hip_height", &hip_height, "hip height [m]", Limits::Range(0.3, 2));
    a->Visit("torso_length", &torso_length, "hip to neck [m]", Limits::Range(0.1, 1.5));
    a->Visit("torso_radius", &torso_radius, "torso radius [m]", Limits::Range(0.02, 0.5));
    a->Visit("head_radius", &head_radius, "head radius [m]", Limits::Range(0.02, 0.3));
    a->Visit("shoulder_width", &shoulder_width, "neck to shoulder sideways [m]", Limits::Range(0, 0.5));
    a->Visit("upper_arm", &upper_arm, "shoulder to elbow [m]", Limits::Range(0.05, 1));
    a->Visit("forearm", &forearm, "elbow to hand [m]", Limits::Range(0.05, 1));
    a->Visit("arm_radius", &arm_radius, "arm radius [m]", Limits::Range(0.01, 0.2));
    a->Visit("handle_length", &handle_length, "blade rim to hand [m]", Limits::Range(0.02, 0.3));
  }
};

/// Segments (capsules from a to b) and spheres of the figure at one instant, world frame [m].
struct OpponentFigure {
  Eigen::Vector3d hip, neck, head, shoulder, elbow, hand, handle_root;
  double torso_radius = 0, head_radius = 0, arm_radius = 0;
};

/// The figure holding a racket in `racket` (blade of `geometry`). Allocation-free.
OpponentFigure PoseOpponentFigure(const sim::RacketState& racket, const models::RacketGeometry& geometry,
                                  const OpponentFigureConfig& config = {});

}  // namespace ttbot::sim
