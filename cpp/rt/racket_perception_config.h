#pragma once
// How ttbot-rt perceives the opponent's racket (the perception issue, item 5): the YAML section
// perception.racket. The robot's side is robot/racket_tracking.h (CRF trackers, 3-D pose); the
// simulated opponent cameras that feed it are rt/sim_opponent_cameras.h.
//
// source "images" (default): each opponent camera renders its image (sim/imaging/opponent_camera_renderer.h)
// and the robot's CRF trackers follow the racket in it.
// source "projected": the cameras deliver the racket pixels directly: the true blade face (what a
// colour score picks: the rubber, not the wooden edge) projected with boundary noise, a few false
// pixels and dropped frames (sim/imaging/racket_disc_mask.h) — the racket's fast vision mode.
// source "truth_plus_noise": TT_OPPONENT_RACKET is the truth plus Gaussian noise (sensing.*).

#include <string>

#include "common/enum_names.h"
#include "common/serialize.h"
#include "perception/racket_pose_estimator.h"
#include "robot/racket_tracking.h"
#include "sim/imaging/opponent_camera_renderer.h"
#include "sim/imaging/opponent_figure.h"
#include "sim/imaging/opponent_image_config.h"

namespace ttbot::rt {

/// Where the robot's view of the opponent's racket comes from (see the header comment).
enum class RacketSource { kImages, kProjected, kTruthPlusNoise };
inline const auto& EnumNames(RacketSource) {
  static constexpr std::array<common::EnumName<RacketSource>, 3> k = {
      {{RacketSource::kImages, "images"}, {RacketSource::kProjected, "projected"}, {RacketSource::kTruthPlusNoise, "truth_plus_noise"}}};
  return k;
}

struct RacketPerceptionConfig {
  RacketSource source = RacketSource::kImages;  ///< truth_plus_noise: sensing.*
  std::string tracker_model;         ///< CRF model file ("": the shipped config/racket_tracker.yaml)
  double min_confidence = 0.05;      ///< images: a tracker below this confidence gives no view [1]
  int mask_margin_px = 12;           ///< images: racket pixels are looked for this far around the tracker's window [pixel]
  double ball_mask_margin_px = 3.0;  ///< images: racket pixels this close to the perceived ball's disc are dropped [pixel]
  sim::OpponentImageConfig images;
  sim::OpponentFigureConfig figure;
  double vertex_noise_px = 0.3;      ///< projected: jitter of the silhouette's outline [pixel]
  double boundary_flip = 0.05;       ///< projected: probability an outline pixel flips [1]
  int false_pixels = 4;              ///< projected: isolated false racket pixels per window
  double drop_probability = 0.002;   ///< a camera's frame is lost [1]
  perception::RacketPoseConfig pose;

  template <class A> void Serialize(A* a) {
    using common::Limits;
    a->Visit("source", &source, "where TT_OPPONENT_RACKET comes from: images, projected or truth_plus_noise");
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
    a->Visit("pose", &pose, "3-D racket pose from the cameras' racket pixels");
  }
};

/// The robot's part of the config (the rest configures the simulated cameras).
inline robot::RacketTrackingConfig RobotPart(const RacketPerceptionConfig& c) {
  robot::RacketTrackingConfig r;
  r.tracker_model = c.tracker_model;
  r.min_confidence = c.min_confidence;
  r.mask_margin_px = c.mask_margin_px;
  r.ball_mask_margin_px = c.ball_mask_margin_px;
  r.pose = c.pose;
  return r;
}

}  // namespace ttbot::rt
