#pragma once
// Shape of a racket blade, shared by the MJCF scene and the ball's contact model. The blade is
// modelled as a flat disc (ITTF sets no blade size; common blades are about 157 x 150 mm, so a
// disc of radius 76 mm covers the same hitting area).

#include "common/serialize.h"

namespace ttbot::models {

struct RacketGeometry {
  double radius = 0.076;          ///< [m]
  double half_thickness = 0.006;  ///< blade plus rubbers, half of it [m]
  double mass = 0.17;             ///< [kg]

  template <class A> void Serialize(A* a) {
    using common::Limits;
    a->Visit("radius", &radius, "blade radius (disc model) [m]", Limits::Range(0.03, 0.2));
    a->Visit("half_thickness", &half_thickness, "half thickness of blade and rubbers [m]", Limits::Range(0.001, 0.03));
    a->Visit("mass", &mass, "racket mass [kg]", Limits::Range(0.05, 0.5));
  }
};

}  // namespace ttbot::models
