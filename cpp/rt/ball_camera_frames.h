#pragma once
// The simulated ball cameras' images and their per-camera detection (the ball camera port of
// rt/sim_ports.h in the image mode: the robot's detector runs on the camera thread, as in a camera
// driver), one 200 Hz frame set at a time on its
// own thread (common/async_stage.h): each simulated camera renders its frame of the world
// (sim/imaging/ball_camera_renderer.h: the ball with blur, table, net, clutter, distractors, the
// opponent, noise, drops, the world's faults) and its BallDetector finds the ball candidates in
// it, hinted by the filter's prediction projected into that camera. The loop then associates,
// triangulates and filters them (perception/ball_pipeline.h).
//
// The tick: Collect the frame set submitted at the previous ball tick (its candidates, stamped
// with its exposure time), then Submit the current one.

#include <array>
#include <memory>
#include <vector>

#include "common/async_stage.h"
#include "models/table.h"
#include "perception/ball_detection.h"
#include "perception/ball_detector.h"
#include "perception/ball_pipeline.h"
#include "robot/ports.h"
#include "sim/imaging/ball_camera_renderer.h"
#include "sim/imaging/ball_image_config.h"
#include "sim/imaging/camera_faults.h"
#include "sim/imaging/opponent_figure.h"
#include "sim/world/camera_rig.h"
#include "sim/world/world.h"

namespace ttbot::rt {

class BallCameraFrames {
 public:
  static constexpr int kMaxCandidates = robot::kMaxBallCandidates;
  static constexpr int kMaxCameras = perception::BallPipeline::kMaxCameras;

  /// `faults`: the world's camera faults (sim/imaging/camera_faults.h), each camera its own.
  BallCameraFrames(const std::vector<models::CameraConfig>& rig, const models::TableConfig& table, double ball_radius,
                   const sim::BallImageConfig& images, const perception::BallDetectorConfig& detector,
                   const models::RacketGeometry& racket, const sim::OpponentFigureConfig& figure,
                   const sim::CameraFaultsConfig& faults, uint64_t seed);

  /// Starts the frame set exposed at t. `hints[c]`/`hinted[c]`: where the ball should be in camera
  /// c (the filter's prediction), or not hinted. False if the previous set was not collected.
  bool Submit(double t, const sim::BallTruth& ball, const sim::RacketState& opponent_racket,
              const Eigen::Vector2d* hints, const bool* hinted);
  /// The set submitted last, once finished (wait: block until it is, for the fast clock).
  bool Collect(bool wait);

  /// Of the collected set: its exposure time and camera c's candidates (n < 0: no frame).
  double t() const { return job_t_; }
  const perception::CameraCandidates* candidates() const { return out_.data(); }
  int n_cameras() const { return n_; }
  int64_t late() const { return stage_->late(); }

 private:
  void Work();

  int n_;
  models::RacketGeometry racket_;
  sim::OpponentFigureConfig figure_;
  std::vector<std::unique_ptr<sim::BallCameraRenderer>> renderers_;
  std::vector<std::unique_ptr<perception::BallDetector>> detectors_;
  // The job.
  double job_t_ = 0;
  sim::BallTruth job_ball_;
  sim::RacketState job_racket_;
  std::array<Eigen::Vector2d, kMaxCameras> job_hints_{};
  std::array<bool, kMaxCameras> job_hinted_{};
  std::array<std::array<perception::BallDetection, kMaxCandidates>, kMaxCameras> detections_{};
  std::array<perception::CameraCandidates, kMaxCameras> out_{};
  std::unique_ptr<common::AsyncStage> stage_;  // last: its thread starts once everything else exists
};

}  // namespace ttbot::rt
