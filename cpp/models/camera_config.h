#pragma once
// A camera's placement and ideal pinhole optics: a position, a point it looks at (world z is
// "up"), field of view, size and frame rate. The simulated cameras are made from it
// (sim/world/camera_rig.h, the MJCF scene) and perception writes their calibrations from it
// (perception/calibration_io.h).

#include <array>
#include <string>

#include "common/serialize.h"

namespace ttbot::models {

struct CameraConfig {
  std::string name = "camera";
  std::array<double, 3> position = {0.0, 0.0, 3.0};  ///< optical centre in the world [m]
  std::array<double, 3> target = {0.0, 0.0, 0.76};   ///< point on the optical axis [m]
  double fovy_deg = 45.0;                             ///< vertical field of view [deg]
  int width = 640;                                    ///< [pixel]
  int height = 480;                                   ///< [pixel]
  double fps = 200.0;                                 ///< frame rate in use [Hz]

  template <class A> void Serialize(A* a) {
    using common::Limits;
    a->Visit("name", &name, "camera name in the MuJoCo model");
    a->Visit("position", &position, "optical centre in the world [m]", Limits::Range(-20, 20));
    a->Visit("target", &target, "a point the camera looks at [m]", Limits::Range(-20, 20));
    a->Visit("fovy_deg", &fovy_deg, "vertical field of view [deg]", Limits::Range(1, 170));
    a->Visit("width", &width, "image width [pixel]", Limits::Range(16, 8192));
    a->Visit("height", &height, "image height [pixel]", Limits::Range(16, 8192));
    a->Visit("fps", &fps, "frame rate [Hz]", Limits::Range(1, 2000));
  }
};

}  // namespace ttbot::models
