#pragma once
// The racket pixels a camera would report for a blade disc (a stand-in for the CRF tracker's
// colour-score mask when testing and benchmarking the 3-D racket pose): the disc's rim — both
// faces when it has a thickness — projected through the lens model and filled as the convex hull
// (the silhouette of a convex solid), with boundary noise and false pixels, in a window around
// it. Simulator side only (allocates).

#include <Eigen/Core>
#include <opencv2/core.hpp>

#include "common/random.h"
#include "perception/camera_model.h"

namespace ttbot::sim {

struct RacketDiscMaskOptions {
  double radius = 0.076;          ///< [m]
  double half_thickness = 0.0;    ///< [m]
  int rim_vertices = 64;
  double vertex_noise_px = 0.0;   ///< Gaussian jitter of each projected rim vertex [pixel]
  double boundary_flip = 0.0;     ///< probability that a pixel on the outline flips
  int false_pixels = 0;           ///< isolated racket pixels anywhere in the window
  int window_margin_px = 8;       ///< window = silhouette's bounding box grown by this [pixel]
};

/// Fills `mask` (CV_8U, window.size()) and `window` (inside the image); false if the disc is
/// behind the camera or its silhouette misses the image.
bool RenderRacketDiscMask(const perception::CameraModel& camera, const Eigen::Vector3d& center,
                          const Eigen::Vector3d& normal, const RacketDiscMaskOptions& options, common::Rng* rng,
                          cv::Mat* mask, cv::Rect* window);

}  // namespace ttbot::sim
