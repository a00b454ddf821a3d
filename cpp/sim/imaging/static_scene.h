#pragma once
// The part of a ball camera's view that never moves, ray cast once per camera at construction:
// a room (floor with a plank texture, four walls, ceiling), the ITTF table top (dark blue,
// white 20 mm side and end lines, 3 mm centre line), the net (a 50 % mesh with a white top
// band) and clutter drawn onto the walls: random rectangles (plain, striped, checked), and
// static ball-coloured distractors (orange spots on the walls, balls lying on the floor).
//
// Every pixel's ray comes from CameraModel::Undistort, so lens distortion is respected
// exactly. The depth image holds the camera-frame z of the nearest opaque surface (the net
// is see-through and not in it), so moving objects can be hidden behind the table or floor.

#include <opencv2/core.hpp>

#include "models/table.h"
#include "perception/camera_model.h"
#include "sim/imaging/ball_image_config.h"
#include "sim/shared_models.h"

namespace ttbot::sim {

struct RoomConfig {
  double half_x = 6.0;   ///< walls at x = ±half_x [m]
  double half_y = 4.5;   ///< walls at y = ±half_y [m]
  double height = 4.0;   ///< ceiling [m]
};

/// Renders the static scene into `bgr` (CV_8UC3, noise-free) and `depth` (CV_32F, camera z [m]).
/// Deterministic in `seed` (clutter layout); the layout is the same for every camera of a rig
/// given the same seed, so the cameras see one room.
void RenderStaticScene(const perception::CameraModel& camera, const models::TableConfig& table,
                       const BallImageConfig& config, uint64_t seed, cv::Mat* bgr, cv::Mat* depth,
                       const RoomConfig& room = {});

}  // namespace ttbot::sim
