#pragma once
// The opponent's racket as the robot perceives it (the anticipation paper's racket tracking), one
// 60 Hz frame set at a time, on its own thread (common/async_stage.h): per opponent camera the racket
// pixels, then perception::RacketPoseEstimator (epipolar rim matching, RANSAC plane, circle
// centre, velocity filter) on the cameras as calibrated.
//
// Frames come from the OpponentCameraPort (robot/ports.h):
//   images         each camera's CRF tracker (perception/racket_crf_tracker.h, the model file the
//                  training job writes) follows the racket's window and reports the racket-
//                  coloured pixels in it, minus the perceived ball's disc; after the 3-D estimate,
//                  a camera whose window disagrees with it is re-centred on the estimate's
//                  re-projection (the paper's repair). The pixels are the red rubber's, so the
//                  fitted plane is that face's: the centre is moved back by the half thickness.
//   racket pixels  (a fast vision mode) the mask goes to the estimator as it is.
// The tick: Collect the frame set exposed at the previous racket tick (its estimate, stamped with
// its exposure time), then Expose and Submit the current one. Between the two the worker is idle:
// that is where a CRF model pushed over LCM is swapped in (SwapTrackers, rt/live_models.h).

#include <memory>
#include <string>
#include <vector>

#include <opencv2/core.hpp>

#include "common/random.h"
#include "models/racket_geometry.h"
#include "perception/camera_model.h"
#include "perception/racket_crf_tracker.h"
#include "perception/racket_pose_estimator.h"
#include "common/async_stage.h"
#include "robot/ports.h"

namespace ttbot::robot {

struct RacketTrackingConfig {
  std::string tracker_model;         ///< CRF model file ("": the shipped config/racket_tracker.yaml)
  double min_confidence = 0.05;      ///< a tracker below this confidence gives no view [1]
  int mask_margin_px = 12;           ///< racket pixels are looked for this far around the tracker's window [pixel]
  double ball_mask_margin_px = 3.0;  ///< racket pixels this close to the perceived ball's disc are dropped [pixel]
  perception::RacketPoseConfig pose;
};

class RacketTracking {
 public:
  /// `calibrated`: the opponent cameras as perception knows them (one per camera of the port).
  RacketTracking(OpponentCameraPort* cameras, const std::vector<perception::CameraModel>& calibrated,
                 const RacketTrackingConfig& config, const models::RacketGeometry& racket, double ball_radius,
                 uint64_t seed);

  /// The frame set submitted last, once finished (wait: block until it is, for the fast clock).
  /// False when none is pending or (realtime) it is not finished yet. *estimate may be !ok.
  bool Collect(bool wait, perception::RacketPoseEstimate* estimate);
  /// Exposes and starts the frame set at t. `perceived_ball`: where the ball pipeline puts the
  /// ball at t (null: unknown); its pixels are taken out of the racket masks, since the orange
  /// ball next to the red rubber at contact would pass the colour score. False if the previous
  /// set was not collected yet (this one is dropped).
  bool Submit(double t, const Eigen::Vector3d* perceived_ball);

  int64_t late() const { return stage_->late(); }
  int64_t dropped() const { return dropped_; }

  // The CRF trackers' model: the file's at start (version 0), then each one swapped in.
  /// Whether CRF trackers run (the port delivers images), i.e. whether a tracker model is used.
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
  int MaskOutBall(int camera, const cv::Rect& window, cv::Mat* mask) const;  // returns the pixels removed

  OpponentCameraPort* cameras_;
  RacketTrackingConfig config_;
  models::RacketGeometry racket_;
  double ball_radius_ = 0.02;
  std::vector<perception::CameraModel> calibrated_;
  std::vector<std::unique_ptr<perception::RacketCrfTracker>> trackers_;  // when the port delivers images
  std::unique_ptr<perception::RacketPoseEstimator> estimator_;
  // The job: input, output.
  double job_t_ = 0;
  bool job_have_perceived_ball_ = false;
  Eigen::Vector3d job_perceived_ball_ = Eigen::Vector3d::Zero();
  bool job_images_ = false;  // the frame set held images (CRF path)
  perception::RacketPoseEstimate job_estimate_;
  std::vector<cv::Mat> masks_;
  std::vector<perception::RacketView> views_;
  int64_t dropped_ = 0;
  int64_t model_version_ = 0;
  int64_t job_model_version_ = -1;
  int64_t collected_model_version_ = -1;
  std::unique_ptr<common::AsyncStage> stage_;  // last: its thread starts once everything else exists
};

}  // namespace ttbot::robot
