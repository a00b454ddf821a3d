#pragma once
// Labelled opponent-camera frames of the simulated opponent's strokes, for training and testing
// the racket tracker (perception/racket_crf_tracker.h): the world and the simulated opponent
// play rallies (opponent/rally_referee.h; the robot's arm is left unpowered, so each rally is
// one opponent stroke), and every opponent camera renders at its frame rate while the
// opponent's racket is in a stroke (backswing, forward swing, follow-through). Each frame carries
// its truth: the projected racket centre and the racket state. Not for the realtime loop
// (it builds a World); deterministic for a seed.

#include <Eigen/Core>
#include <cstdint>
#include <functional>
#include <opencv2/core.hpp>
#include <string>

#include "common/serialize.h"
#include "perception/racket_crf_learning.h"
#include "sim/imaging/opponent_camera_renderer.h"
#include "sim/imaging/opponent_image_config.h"

namespace ttbot::rt {

struct RacketRecordingOptions {
  int strokes = 10;
  uint64_t seed = 1;
  std::string player = "A";
  double max_sim_s = 600.0;  ///< gives up after this much simulated time [s]
  sim::OpponentImageConfig image;
};

struct RecordedFrame {
  int stroke = 0;             ///< 0-based stroke index
  int camera = 0;             ///< index into CameraRig::opponent_cameras
  double t = 0.0;             ///< [s]
  const cv::Mat* image = nullptr;   ///< 8-bit BGR, valid during the callback
  const sim::OpponentCameraRenderer* renderer = nullptr;  ///< for VisibleFaceMask()
  sim::RacketState racket;  ///< truth
  Eigen::Vector2d racket_px = Eigen::Vector2d::Zero();  ///< projected true racket centre [pixel]
  bool racket_in_front = false;  ///< the centre projects (in front of the camera)
};

/// Calls `on_frame` for every delivered frame (dropped frames are skipped) until `strokes`
/// strokes have been recorded; `on_stroke_end(stroke)` after each. Returns the strokes recorded.
int RecordRacketStrokes(const RacketRecordingOptions& options, const std::function<void(const RecordedFrame&)>& on_frame,
                        const std::function<void(int)>& on_stroke_end = {});

/// The recorded strokes as a CRF training set: per camera and stroke one sequence of frames
/// (colour index + true-face bit per pixel, perception/racket_crf_learning.h), labelled with the
/// configuration whose window centre is nearest the projected true racket centre, cropped to the
/// labels' bounding box grown by window_px + max_displacement_px. A sequence is cut where the
/// label leaves the image or jumps beyond max_displacement_px (counted in *cuts).
perception::RacketCrfTrainingSet RecordRacketTrainingSet(const RacketRecordingOptions& options, int window_px,
                                                         int step_px, int max_displacement_px, int* cuts = nullptr);

}  // namespace ttbot::rt
