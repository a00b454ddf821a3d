#pragma once
// Where the simulated cameras are. Ball cameras (4, 200 fps in use) stand around and above the
// table; opponent cameras (3, 60 fps in use) hang above the robot and look at the opponent's
// half. Each camera is a position and a point it looks at, with the world z axis as "up"; the
// MJCF scene (sim/world/scene_mjcf.h) turns that into MuJoCo's camera frame (looking along −z, y up).

#include <map>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

#include "common/serialize.h"
#include "models/camera_config.h"
#include "sim/shared_models.h"

namespace ttbot::sim {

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

  /// Camera names are distinct across both lists: the MJCF scene names its cameras by them (MuJoCo
  /// refuses a repeated name) and a calibration is <name>.yaml.
  void Check() const {
    std::map<std::string, std::string> where;  // name -> "ball_cameras[i]"
    for (const auto& [key, list] : {std::pair{"ball_cameras", &ball_cameras}, std::pair{"opponent_cameras", &opponent_cameras}})
      for (std::size_t i = 0; i < list->size(); ++i) {
        const std::string here = std::string(key) + "[" + std::to_string(i) + "]";
        const auto [it, fresh] = where.emplace((*list)[i].name, here);
        if (!fresh) throw std::invalid_argument(it->second + " and " + here + " are both named '" + it->first + "'");
      }
  }
};

}  // namespace ttbot::sim
