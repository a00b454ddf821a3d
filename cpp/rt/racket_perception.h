#pragma once
// The opponent's racket as ttbot-rt perceives it (the perception issue, item 5), one 60 Hz frame
// set at a time, on its own thread (rt/async_stage.h): per opponent camera the racket pixels,
// then perception::RacketPoseEstimator (epipolar rim matching, RANSAC plane, circle centre,
// velocity filter) on the cameras as calibrated.
//
// source "images" (default): each opponent camera renders its image (imaging/opponent_camera_renderer.h),
// the camera's CRF tracker (perception/racket_crf_tracker.h, the model file the training job
// writes) follows the racket's window and reports the racket-coloured pixels in it; after the
// 3-D estimate, a camera whose window disagrees with it is re-centred on the estimate's
// re-projection (the paper's repair). The pixels are the red rubber's, so the fitted plane is
// that face's: the centre is moved back by the half thickness along the normal.
// source "projected": the racket pixels are the true blade face (what a colour score picks: the
// rubber, not the wooden edge) projected through the simulated camera with boundary noise, a few false pixels and
// dropped frames (imaging/racket_disc_mask.h) — the racket's fast vision mode.
// The tick: Collect the frame set submitted at the previous racket tick (its estimate, stamped
// with its exposure time), then Submit the current one. Between the two the worker is idle: that
// is where a CRF model pushed over LCM is swapped in (SwapTrackers, rt/live_models.h).

#include <memory>
#include <string>
#include <vector>

#include <opencv2/core.hpp>

#include "common/random.h"
#include "common/serialize.h"
#include "imaging/opponent_camera_renderer.h"
#include "imaging/opponent_figure.h"
#include "imaging/opponent_image_config.h"
#include "perception/camera_model.h"
#include "perception/racket_crf_tracker.h"
#include "perception/racket_pose_estimator.h"
#include "rt/async_stage.h"
#include "world/camera_rig.h"
#include "world/racket_geometry.h"
#include "world/table.h"
#include "world/world.h"

namespace ttbot::rt {

struct RacketPerceptionConfig {
  std::string source = "images";     ///< "images", "projected" or "truth_plus_noise" (sensing.*)
  std::string tracker_model;         ///< CRF model file ("": the shipped racket_tracker.yaml, common/shipped_file.h)
  double min_confidence = 0.05;      ///< images: a tracker below this confidence gives no view [1]
  int mask_margin_px = 12;           ///< images: racket pixels are looked for this far around the tracker's window [pixel]
  double ball_mask_margin_px = 3.0;  ///< images: racket pixels this close to the perceived ball's disc are dropped [pixel]
  imaging::OpponentImageConfig images;
  imaging::OpponentFigureConfig figure;
  double vertex_noise_px = 0.3;      ///< projected: jitter of the silhouette's outline [pixel]
  double boundary_flip = 0.05;       ///< projected: probability an outline pixel flips [1]
  int false_pixels = 4;              ///< projected: isolated false racket pixels per window
  double drop_probability = 0.002;   ///< a camera's frame is lost [1]
  int dead_camera = -1;              ///< this opponent camera delivers nothing (−1: none)
  perception::RacketPoseConfig pose;

  template <class A> void Serialize(A* a) {
    using common::Limits;
    a->Visit("source", &source, "where TT_OPPONENT_RACKET comes from",
             Limits::OneOf({"images", "projected", "truth_plus_noise"}));
    a->Visit("tracker_model", &tracker_model, "CRF tracker model file (\"\": the shipped one)");
    a->Visit("min_confidence", &min_confidence, "images: least tracker confidence of a usable view [1]", Limits::Range(0, 1));
    a->Visit("mask_margin_px", &mask_margin_px, "images: racket pixels searched this far around the window [pixel]",
             Limits::Range(0, 200));
    a->Visit("ball_mask_margin_px", &ball_mask_margin_px, "images: drop racket pixels this close to the perceived ball [pixel]",
             Limits::Range(0, 100));
    a->Visit("images", &images, "images: the opponent cameras' rendering");
    a->Visit("figure", &figure, "images: the opponent's drawn body");
    a->Visit("vertex_noise_px", &vertex_noise_px, "projected: outline jitter [pixel]", Limits::Range(0, 10));
    a->Visit("boundary_flip", &boundary_flip, "projected: probability an outline pixel flips [1]", Limits::Range(0, 1));
    a->Visit("false_pixels", &false_pixels, "projected: false racket pixels per window", Limits::Range(0, 10000));
    a->Visit("drop_probability", &drop_probability, "probability a camera frame is lost [1]", Limits::Range(0, 1));
    a->Visit("dead_camera", &dead_camera, "index of an opponent camera that delivers nothing (-1: none)", Limits::Range(-1, 7));
    a->Visit("pose", &pose, "3-D racket pose from the cameras' racket pixels");
  }
};

class RacketPerception {
 public:
  /// `rig`: the simulated cameras; `calibrated`: the same cameras as perception knows them.
  RacketPerception(const std::vector<world::CameraConfig>& rig, const std::vector<perception::CameraModel>& calibrated,
                   const RacketPerceptionConfig& config, const world::TableConfig& table,
                   const world::RacketGeometry& racket, double ball_radius, uint64_t seed);

  /// The frame set submitted last, once finished (wait: block until it is, for the fast clock).
  /// False when none is pending or (realtime) it is not finished yet. *estimate may be !ok.
  bool Collect(bool wait, perception::RacketPoseEstimate* estimate);
  /// Starts the frame set exposed at t with the racket at `racket`. False if the previous one
  /// was not collected yet (this frame set is dropped).
  /// `ball_pos`/`ball_present`: the simulated ball (drawn in the images); `perceived_ball`: where
  /// the ball pipeline puts it at t (null: unknown) — its pixels are taken out of the racket masks,
  /// since the orange ball next to the red rubber at contact would pass the colour score.
  bool Submit(double t, const world::RacketState& racket, const Eigen::Vector3d& ball_pos, bool ball_present,
              const Eigen::Vector3d* perceived_ball);

  int64_t late() const { return stage_->late(); }
  int64_t dropped() const { return dropped_; }

  // [models pushed over LCM] The CRF trackers' model: the file's at start (version 0), then
  // each one swapped in.
  /// Whether CRF trackers run (source "images"), i.e. whether a tracker model is used at all.
  bool uses_trackers() const { return !trackers_.empty(); }
  /// A frame set was submitted and not collected yet (the worker may be using the trackers).
  bool frame_set_in_flight() const { return stage_->in_flight(); }
  /// Replaces the trackers by `trackers` (one per opponent camera, built for its image size, off
  /// the loop), each continuing its predecessor's chain (RacketCrfTracker::ContinueFrom); the old
  /// ones end up in *trackers, for the caller to free off the loop. Only while no frame set is in
  /// flight (between Collect and Submit); false, and nothing changes, otherwise. Realtime safe.
  bool SwapTrackers(std::vector<std::unique_ptr<perception::RacketCrfTracker>>* trackers, int64_t version);
  /// Version of the trackers' model now in use (the next Submit's).
  int64_t model_version() const { return model_version_; }
  /// Version of the model that made the frame set last collected (−1 without trackers).
  int64_t collected_model_version() const { return collected_model_version_; }

 private:
  void Work();  // on the stage's thread
  void ProjectedViews();
  void ImageViews();
  int MaskOutBall(int camera, const cv::Rect& window, cv::Mat* mask) const;  // returns the pixels removed

  RacketPerceptionConfig config_;
  world::RacketGeometry racket_;
  double ball_radius_ = 0.02;
  std::vector<perception::CameraModel> true_cameras_;
  std::vector<perception::CameraModel> calibrated_;
  std::vector<std::unique_ptr<imaging::OpponentCameraRenderer>> renderers_;   // images
  std::vector<std::unique_ptr<perception::RacketCrfTracker>> trackers_;       // images
  std::unique_ptr<perception::RacketPoseEstimator> estimator_;
  common::Rng rng_;
  // The job: input, output.
  double job_t_ = 0;
  world::RacketState job_racket_;
  Eigen::Vector3d job_ball_ = Eigen::Vector3d::Zero();
  bool job_ball_present_ = false;
  bool job_have_perceived_ball_ = false;
  Eigen::Vector3d job_perceived_ball_ = Eigen::Vector3d::Zero();
  perception::RacketPoseEstimate job_estimate_;
  std::vector<cv::Mat> masks_;
  std::vector<perception::RacketView> views_;
  int64_t dropped_ = 0;
  int64_t model_version_ = 0;             // [models pushed over LCM]
  int64_t job_model_version_ = -1;
  int64_t collected_model_version_ = -1;
  std::unique_ptr<AsyncStage> stage_;  // last: its thread starts once everything else exists
};

}  // namespace ttbot::rt
