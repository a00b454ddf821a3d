#pragma once
// Where the simulated cameras are. Ball cameras (4, 200 fps in use) stand around and above the
// table; opponent cameras (3, 60 fps in use) hang above the robot and look at the opponent's
// half. Each camera is a position and a point it looks at, with the world z axis as "up"; the
// MJCF scene (world/scene_mjcf.h) turns that into MuJoCo's camera frame (looking along −z, y up).

#include <array>
#include <string>
#include <vector>

#include "common/serialize.h"

namespace ttbot::world {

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

struct CameraRig {
  std::vector<CameraConfig> ball_cameras = {
      // Two high on each side of the table, each pair seeing both halves with a wide baseline.
      {"ball_cam_0", {-2.0, 1.6, 2.6}, {-0.4, 0.0, 0.9}, 60.0, 640, 480, 200.0},
      {"ball_cam_1", {-2.0, -1.6, 2.6}, {-0.4, 0.0, 0.9}, 60.0, 640, 480, 200.0},
      {"ball_cam_2", {1.2, 1.8, 2.6}, {-0.2, 0.0, 0.9}, 60.0, 640, 480, 200.0},
      {"ball_cam_3", {1.2, -1.8, 2.6}, {-0.2, 0.0, 0.9}, 60.0, 640, 480, 200.0},
  };
  std::vector<CameraConfig> opponent_cameras = {
      // Above and behind the robot, looking over the table at the opponent's stroke volume; the
      // side ones 2 m out, so that seen from the opponent the three are ~27° apart (a blade edge-on
      // to one camera is still well open to the others).
      {"opponent_cam_0", {-2.6, 0.0, 2.5}, {2.0, 0.0, 1.1}, 40.0, 640, 480, 60.0},
      {"opponent_cam_1", {-2.0, 2.0, 2.6}, {2.0, 0.0, 1.1}, 40.0, 640, 480, 60.0},
      {"opponent_cam_2", {-2.0, -2.0, 2.6}, {2.0, 0.0, 1.1}, 40.0, 640, 480, 60.0},
  };

  template <class A> void Serialize(A* a) {
    a->Visit("ball_cameras", &ball_cameras, "cameras that track the ball (200 fps)");
    a->Visit("opponent_cameras", &opponent_cameras, "cameras that track the opponent's racket (60 fps)");
  }
};

}  // namespace ttbot::world
