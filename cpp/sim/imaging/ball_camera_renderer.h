#pragma once
// Images of one simulated ball camera (the perception issue, item 1), cheap enough to render
// 4 × 200 frames per second inside the realtime loop.
//
// Built once: the static scene (imaging/static_scene.h) as a noise-free image and a depth
// image, and the "exposed" background = gain · scene + noise. Per frame (Render):
//   1. a dead camera (t ≥ dead_after_s ≥ 0, or the fault plan's death) or a dropped frame
//      (probability frame_drop_probability, or a fault's burst) delivers nothing; a frozen camera
//      (imaging/camera_fault_state.h) delivers its last frame's buffer untouched;
//   2. last frame's ball rectangle is restored from the exposed background;
//   3. gain_band_rows rows of the exposed background are re-exposed with the current gain
//      (SensorNoise's slow drift) and fresh noise — the gain reaches the whole image in
//      height / gain_band_rows frames, and static pixels get temporal noise that way;
//   4. the opponent (figure: capsules for legs, torso, head, arm; racket: blade polygon with
//      the red or black side facing, wooden handle; two moving ball-coloured distractors, a
//      wristband on the forearm and a logo on the chest) is redrawn only when one of its
//      projected points or radii moved by figure_redraw_px, or the ball's rectangle touches
//      it; otherwise it stays in the frame and step 3 leaves its rectangles alone. A redraw
//      restores its old rectangles first;
//   5. the parts are drawn far to near (painter's order by camera depth), each only in its
//      bounding box, hidden where the table or floor is in front; the ball last or in depth
//      order (imaging/ball_sprite.h: supersampled coverage, shading, motion blur over the
//      exposure); last, a fault's false blob (a ball's colour, shading and size at the blob's
//      depth, in front of everything), restored like the ball on the next frame.
// The ball touching the opponent's rectangles forces a redraw, so occlusion between them
// follows depth order. Simplifications: the net is see-through for moving parts (a mesh);
// table legs and the table's edge faces are not drawn.
// Points go through CameraModel::Project, so lens distortion is respected (far outside the
// field of view, where the lens polynomial folds back, a radial extension of it); shapes are
// drawn in the image around their projected points (radius f r / z). No allocation after construction.

#include <Eigen/Core>
#include <array>
#include <cstdint>
#include <opencv2/core.hpp>

#include "models/table.h"
#include "perception/camera_model.h"
#include "sim/imaging/ball_image_config.h"
#include "sim/imaging/ball_sprite.h"
#include "sim/imaging/camera_fault_state.h"
#include "sim/imaging/canvas.h"
#include "sim/imaging/opponent_figure.h"
#include "sim/imaging/sensor_noise.h"
#include "sim/shared_models.h"
#include "sim/world/world.h"

namespace ttbot::sim {

/// Where the ball went in the last rendered frame (for tests and evaluation; truth, not vision).
struct BallRenderInfo {
  bool drawn = false;                                 ///< some of it inside the image
  Eigen::Vector2d centre_px = Eigen::Vector2d::Zero();  ///< projected centre at t [pixel]
  double radius_px = 0;                               ///< projected radius [pixel]
  double visible_fraction = 0;                        ///< coverage not hidden by the static scene
};

class BallCameraRenderer {
 public:
  static constexpr int kMaxDirty = 16;

  /// `faults`: this camera's faults (none by default), drawn from their own stream `fault_seed`.
  BallCameraRenderer(const perception::CameraModel& camera, const models::TableConfig& table, double ball_radius,
                     const BallImageConfig& config, uint64_t seed, const CameraFaultPlan& faults = {},
                     uint64_t fault_seed = 0);

  /// Renders the frame whose exposure is centred on t: the ball at p(t) moving with v (motion
  /// blur over the exposure), the opponent's figure (may be null) and racket (may be null).
  /// Returns false if the frame is dropped or the camera is dead; then *image is null.
  /// Allocation-free.
  bool Render(double t, const Eigen::Vector3d& ball_pos, const Eigen::Vector3d& ball_vel, bool ball_present,
              const OpponentFigure* figure, const sim::RacketState* opponent_racket, const cv::Mat** image);

  const BallRenderInfo& last_ball() const { return ball_info_; }
  const perception::CameraModel& camera() const { return camera_; }
  const cv::Mat& static_scene() const { return scene_; }  ///< noise-free, gain 1
  const cv::Mat& static_depth() const { return depth_; }
  int64_t frames_dropped() const { return dropped_; }  ///< by frame_drop_probability
  const CameraFaultState& faults() const { return faults_; }
  /// Where the false blob of the last rendered frame was drawn (empty: none).
  const PixelRect& last_false_blob() const { return blob_rect_; }
  int64_t figure_redraws() const { return figure_redraws_; }
  double gain() const { return noise_.gain(); }

 private:
  static constexpr int kFigureKey = 64;
  void ExposeRows(int y0, int y1, const PixelRect* keep, int n_keep);
  void DrawMoving(const Eigen::Vector3d& ball_pos, const Eigen::Vector3d& ball_vel, bool ball_present,
                  const OpponentFigure* figure, const sim::RacketState* racket, const BallSample* blob);
  /// CameraModel::Project inside the lens model's valid field, a radial extension beyond it.
  bool ProjectPoint(const Eigen::Vector3d& world, Eigen::Vector2d* pixel) const;
  double Depth(const Eigen::Vector3d& p) const { return (camera_.R * p + camera_.t).z(); }

  perception::CameraModel camera_;
  models::TableConfig table_;
  double ball_radius_;
  BallImageConfig config_;
  cv::Mat depth_, scene_, exposed_, frame_;  // depth_ first: scene_'s initialiser fills it
  SensorNoise noise_;
  Canvas canvas_;
  BallSprite sprite_;
  double valid_radius_;  // normalised radius up to which the lens polynomial is trusted
  std::array<PixelRect, kMaxDirty> figure_rects_{};  // the figure's parts as last drawn
  int n_figure_rects_ = 0;
  std::array<double, kFigureKey> figure_key_{};       // their projected points and radii then
  int n_figure_key_ = -1;
  int64_t figure_redraws_ = 0;
  PixelRect ball_rect_;
  CameraFaultState faults_;
  PixelRect blob_rect_;
  int band_row_ = 0;
  double last_t_ = 0;
  bool first_ = true;
  bool delivered_ = false;  // some frame was drawn (a frozen camera has one to repeat)
  int64_t dropped_ = 0;
  BallRenderInfo ball_info_;
};

}  // namespace ttbot::sim
