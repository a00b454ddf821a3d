#pragma once
// How ttbot-rt perceives the ball and the opponent's racket (the perception issue).
//
// ball_source:
//   "images"            (default) each ball camera renders its image and a detector finds the ball
//                       in it (rt/ball_camera_frames.h, on its own thread; one frame of latency),
//                       then the ball pipeline below
//   "projected"         the fast vision mode: each ball camera reports the true ball projected to
//                       pixels with noise, misses, drops and false blobs (imaging/projected_ball_camera.h),
//                       then the real pipeline: association, triangulation, Kalman filter
//   "truth_plus_noise"  the striking issue's feed: truth plus Gaussian noise on TT_BALL_STATE (sensing.*)
// racket.source: "projected" (the racket's fast vision mode, rt/racket_perception.h) or
// "truth_plus_noise" (sensing.racket_*).
// calibration_dir: OpenCV FileStorage YAML per camera, <dir>/<camera name>.yaml (perception/calibration_io.h);
// "" takes the calibrations from the rig's geometry (world.cameras), i.e. perfect ones.
// Dead, frozen, dropping or miscalibrated cameras and false blobs are the world's, not perception's:
// the top-level section `faults` (sim/imaging/camera_faults.h).
// target_model: the GP target predictor's model file loaded at start (wire/gp_model_message.h; a
// bad file is a configuration error naming the reason); "": no target prediction until a model
// is pushed on TT_MODEL_GP.

#include <array>
#include <string>

#include "common/serialize.h"
#include "perception/ball_detector_config.h"
#include "perception/ball_pipeline.h"
#include "perception/swing_detector.h"
#include "rt/racket_perception_config.h"
#include "sim/imaging/ball_image_config.h"
#include "sim/imaging/projected_ball_camera.h"

namespace ttbot::rt {

/// Where the planner's ball state comes from (see above).
enum class BallSource { kImages, kProjected, kTruthPlusNoise };
inline const auto& EnumNames(BallSource) {
  static constexpr std::array<common::EnumName<BallSource>, 3> k = {
      {{BallSource::kImages, "images"}, {BallSource::kProjected, "projected"}, {BallSource::kTruthPlusNoise, "truth_plus_noise"}}};
  return k;
}

struct PerceptionConfig {
  BallSource ball_source = BallSource::kImages;
  std::string calibration_dir;
  sim::BallImageConfig images = [] {
    sim::BallImageConfig c;
    c.frame_drop_probability = 0.002;  // in the loop a frame is lost now and then (USB, driver)
    return c;
  }();
  perception::BallDetectorConfig detector;
  sim::ProjectedBallConfig projected;
  perception::BallPipelineConfig ball;
  RacketPerceptionConfig racket;
  perception::SwingDetectorConfig swing;
  std::string target_model;  ///< GP target predictor model file ("": none until one is pushed)

  template <class A> void Serialize(A* a) {
    using common::Limits;
    a->Visit("ball_source", &ball_source, "where the planner's ball state comes from: images, projected or truth_plus_noise");
    a->Visit("calibration_dir", &calibration_dir, "directory of <camera>.yaml calibrations (\"\": from the rig)");
    a->Visit("images", &images, "images: the ball cameras' rendering");
    a->Visit("detector", &detector, "images: the per-camera ball detector");
    a->Visit("projected", &projected, "fast vision mode: truth projected to pixels with noise and dropouts");
    a->Visit("ball", &ball, "ball pipeline: association, triangulation, filter");
    a->Visit("racket", &racket, "the opponent's racket: racket pixels per camera, 3-D pose");
    a->Visit("swing", &swing, "when the opponent's swing starts, from the perceived racket speed");
    a->Visit("target_model", &target_model,
             "GP target predictor model file, a gp_target_model_t's LCM encoding (\"\": none until one is pushed on TT_MODEL_GP)");
  }
};

}  // namespace ttbot::rt
