#pragma once
// Images of one opponent camera (60 fps, sim::CameraRig::opponent_cameras): the opponent's
// figure (imaging/opponent_figure.h), its racket and the ball over the static hall
// (imaging/hall_background.h), with sensor noise, frame drops and a camera that can die.
//
// The racket (ITTF): a blade disc of radius R and thickness 2h; the RED rubber is the face on the
// side of sim::RacketState::normal n, at centre + h n; the BLACK rubber is the other face, at
// centre − h n; the wooden edge joins them; the handle runs from the rim to the hand. Each face is
// drawn as its true projected ellipse: rim_points points of the 3-D rim circle projected with
// CameraModel::Project, filled with 1/16-pixel vertex precision and anti-aliased edges. The edge
// is the convex hull of both rims (the projected cylinder). Parts are drawn far to near
// (painter's order by depth of each part's centre).
//
// Per frame only the changed region is redrawn: last frame's dirty rectangle is restored from the
// background, the moving parts drawn, and per-frame noise added inside the new dirty rectangle
// (elsewhere the background's fixed noise pattern remains). No allocation of its own after
// construction; OpenCV 4.6's cv::fillConvexPoly still makes one small vector per filled polygon
// (9 per frame) — to be replaced by an own scan-line filler.

#include <Eigen/Core>
#include <array>
#include <cstdint>
#include <opencv2/core.hpp>
#include <vector>

#include "common/random.h"
#include "models/racket_geometry.h"
#include "models/table.h"
#include "perception/camera_model.h"
#include "sim/imaging/opponent_figure.h"
#include "sim/imaging/opponent_image_config.h"
#include "sim/shared_models.h"
#include "sim/world/world.h"

namespace ttbot::sim {

class OpponentCameraRenderer {
 public:
  static constexpr int kMaxRimPoints = 256;

  OpponentCameraRenderer(const perception::CameraModel& camera, const models::TableConfig& table,
                         const models::RacketGeometry& racket, const OpponentImageConfig& config, uint64_t seed);

  /// Frame at time t [s]. `ball_pos` may be null (no ball drawn). *image points at the renderer's
  /// frame buffer (valid until the next call). False when the frame is dropped or the camera is
  /// dead (the buffer then still holds the last frame).
  bool Render(double t, const sim::RacketState& racket, const OpponentFigure& figure,
              const Eigen::Vector3d* ball_pos, const cv::Mat** image);

  /// 255 on the pixels of the visible rubber face of the last Render call, else 0 (the truth
  /// for training and tests; `mask` gets the image's size). Which face it was: last_face_red().
  void VisibleFaceMask(cv::Mat* mask) const;
  bool last_face_red() const { return face_red_; }

  const cv::Mat& background() const { return background_; }
  const perception::CameraModel& camera() const { return camera_; }

 private:
  struct Part;
  void DrawPart(const Part& part);
  bool ProjectRim(const Eigen::Vector3d& centre, const Eigen::Vector3d& u, const Eigen::Vector3d& v,
                  cv::Point* out) const;
  void Grow(const cv::Point* pts, int n);  // extends the dirty box by fixed-point points
  void AddNoise(const cv::Rect& r);

  perception::CameraModel camera_;
  models::TableConfig table_;
  models::RacketGeometry racket_;
  OpponentImageConfig config_;
  common::Rng rng_;
  cv::Mat background_, frame_;
  cv::Rect dirty_;          // drawn last frame (restored before drawing)
  cv::Rect box_;            // being drawn this frame
  std::vector<int8_t> noise_;  // Gaussian noise texture, read at random offsets
  int n_rim_;
  std::array<cv::Point, kMaxRimPoints> front_, back_;    // projected rims, fixed point
  std::array<cv::Point, 2 * kMaxRimPoints + 1> hull_;
  std::array<cv::Point, 2 * kMaxRimPoints> hull_in_;
  bool face_red_ = true;
  bool face_ok_ = false;
};

}  // namespace ttbot::sim
