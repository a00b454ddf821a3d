#pragma once
// The static part of an opponent camera's image: the table with its lines and the net, the
// hall's floor, court barriers and walls, and coloured clutter (a share of it in racket-like
// reds), ray cast once per pixel through the camera model (so lens distortion is exact), with
// a fixed noise pattern. The renderer (imaging/opponent_camera_renderer.h) copies it back
// wherever the moving scene was drawn in the last frame.
//
// Hall (world frame of world/table.h): floor z = 0; barriers 0.7 m high at x = ±4 m and
// y = ±3.5 m; walls at x = ±6 m and y = ±5 m, 6 m high.

#include <cstdint>
#include <opencv2/core.hpp>

#include "models/table.h"
#include "perception/camera_model.h"
#include "sim/imaging/opponent_image_config.h"
#include "sim/shared_models.h"

namespace ttbot::sim {

/// An 8-bit BGR image of the camera's size. Deterministic for a seed.
cv::Mat RenderHallBackground(const perception::CameraModel& camera, const models::TableConfig& table,
                             const OpponentImageConfig& config, uint64_t seed);

}  // namespace ttbot::sim
