#pragma once
// The ITTF table and net (see shared/PHYSICS.md), in the world frame:
// origin on the floor under the table's centre, x along the long axis towards the opponent
// (the robot stands at x < 0), y to the robot's left, z up.

#include "common/serialize.h"

namespace ttbot::models {

struct TableConfig {
  double length = 2.74;           ///< along x [m]
  double width = 1.525;           ///< along y [m]
  double height = 0.76;           ///< top surface above the floor [m]
  double thickness = 0.025;       ///< of the top [m]
  double net_height = 0.1525;     ///< above the top surface [m]
  double net_overhang = 0.1525;   ///< beyond each side line [m]
  double net_thickness = 0.004;   ///< [m]

  double half_length() const { return 0.5 * length; }
  double half_width() const { return 0.5 * width; }
  double net_half_width() const { return 0.5 * width + net_overhang; }
  double net_top() const { return height + net_height; }

  template <class A> void Serialize(A* a) {
    using common::Limits;
    a->Visit("length", &length, "table length along x [m]", Limits::Range(0.5, 5.0));
    a->Visit("width", &width, "table width along y [m]", Limits::Range(0.3, 3.0));
    a->Visit("height", &height, "height of the playing surface [m]", Limits::Range(0.3, 1.5));
    a->Visit("thickness", &thickness, "thickness of the table top [m]", Limits::Range(0.005, 0.2));
    a->Visit("net_height", &net_height, "net height above the surface [m]", Limits::Range(0.0, 0.5));
    a->Visit("net_overhang", &net_overhang, "net overhang beyond each side line [m]", Limits::Range(0.0, 0.5));
    a->Visit("net_thickness", &net_thickness, "net thickness [m]", Limits::Range(0.001, 0.05));
  }
};

}  // namespace ttbot::models
