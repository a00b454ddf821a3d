#pragma once
// Parameters of the per-camera ball detector (perception/ball_detector.h) and its parts.
// Pixel values are 8-bit DN of a BGR image.

#include <stdexcept>

#include "common/serialize.h"

namespace ttbot::perception {

struct BallDetectorConfig {
  // Colour model (perception/ball_colour_model.h).
  int min_red = 110;               ///< R ≥ this
  int min_red_minus_green = 65;    ///< R − G ≥ this (skin and wood fail)
  int min_green_minus_blue = 25;   ///< G − B ≥ this (red rubber fails)
  int min_rise = 40;               ///< (R − B) − background (R − B) ≥ this
  int weight_floor = 10;           ///< centroid weights start above this rise (≈ 3.5 σ of the noise)
  double full_weight_fraction = 0.55; ///< weight 1 from this fraction of the blob's largest rise
  double expected_green_ratio = 0.43;  ///< G / R of the ball
  double green_ratio_tolerance = 0.12;
  // Background model (perception/ball_background_model.h).
  int background_shift = 3;        ///< running average weight 2^−shift per visit
  int background_rows_per_frame = 12;
  // Blobs (perception/ball_blob_extractor.h).
  int min_area = 3;                ///< [pixel]
  int max_area = 1200;             ///< [pixel]
  double min_radius_px = 0.8;
  double max_radius_px = 14.0;
  double max_elongation = 4.0;     ///< major / minor axis (motion blur stretches the ball)
  int centroid_margin = 2;         ///< the centroid's window reaches this far past the blob [pixel]
  // Tracking.
  int roi_min_half = 10;           ///< [pixel]
  double roi_radius_factor = 3.0;  ///< ROI half size ≥ this × radius
  double roi_motion_factor = 1.5;  ///< ... + this × predicted image motion per frame
  int lost_after = 2;              ///< ROI frames without the ball before a full search
  int acquire_step = 3;            ///< grid of the full-frame search [pixel]; ≤ 1.4 × smallest radius
  int max_seeds = 24;              ///< blobs grown per full search
  double static_px = 0.75;         ///< a blob that moved less than this since the last frame is static [pixel]
  double max_jump_px = 60.0;       ///< farther than this from every blob of the last frame: new, not moving [pixel]
  double static_penalty = 0.25;    ///< score factor of a static blob in a full search
  int static_frames = 10;          ///< a track this many frames slower than static_px is dropped
  double min_score = 0.15;

  void Check() const {
    auto fail = [](const char* field, const char* why) {
      throw std::invalid_argument(std::string("BallDetectorConfig.") + field + " " + why);
    };
    if (acquire_step < 1) fail("acquire_step", "must be >= 1");
    if (min_area < 1 || max_area < min_area) fail("max_area", "must be >= min_area >= 1");
    if (!(min_radius_px > 0 && max_radius_px > min_radius_px)) fail("max_radius_px", "must exceed min_radius_px > 0");
    if (background_shift < 0 || background_shift > 10) fail("background_shift", "must be in [0, 10]");
    if (background_rows_per_frame < 1) fail("background_rows_per_frame", "must be >= 1");
    if (!(full_weight_fraction > 0 && full_weight_fraction <= 1)) fail("full_weight_fraction", "must be in (0, 1]");
    if (roi_min_half < 2) fail("roi_min_half", "must be >= 2");
    if (max_seeds < 1) fail("max_seeds", "must be >= 1");
  }

  template <class A> void Serialize(A* a) {
    using common::Limits;
    a->Visit("min_red", &min_red, "ball colour: R at least [DN]", Limits::Range(0, 255));
    a->Visit("min_red_minus_green", &min_red_minus_green, "ball colour: R - G at least [DN]", Limits::Range(-255, 255));
    a->Visit("min_green_minus_blue", &min_green_minus_blue, "ball colour: G - B at least [DN]", Limits::Range(-255, 255));
    a->Visit("min_rise", &min_rise, "(R - B) above the background's at least [DN]", Limits::Range(0, 510));
    a->Visit("weight_floor", &weight_floor, "centroid weights start above this rise [DN]", Limits::Range(0, 255));
    a->Visit("full_weight_fraction", &full_weight_fraction, "weight 1 from this fraction of the blob's top rise [1]", Limits::Range(0.05, 1));
    a->Visit("expected_green_ratio", &expected_green_ratio, "G / R of the ball [1]", Limits::Range(0, 1));
    a->Visit("green_ratio_tolerance", &green_ratio_tolerance, "scale of the G / R score [1]", Limits::Range(0.01, 1));
    a->Visit("background_shift", &background_shift, "background running average weight 2^-shift [1]", Limits::Range(0, 10));
    a->Visit("background_rows_per_frame", &background_rows_per_frame, "background rows updated per frame [rows]", Limits::Range(1, 8192));
    a->Visit("min_area", &min_area, "smallest blob [pixel]", Limits::Range(1, 1e6));
    a->Visit("max_area", &max_area, "largest blob [pixel]", Limits::Range(1, 1e6));
    a->Visit("min_radius_px", &min_radius_px, "smallest ball radius [pixel]", Limits::Range(0.1, 100));
    a->Visit("max_radius_px", &max_radius_px, "largest ball radius [pixel]", Limits::Range(0.2, 500));
    a->Visit("max_elongation", &max_elongation, "largest major/minor axis ratio of a blob [1]", Limits::Range(1, 50));
    a->Visit("centroid_margin", &centroid_margin, "centroid window margin around the blob [pixel]", Limits::Range(0, 10));
    a->Visit("roi_min_half", &roi_min_half, "smallest ROI half size [pixel]", Limits::Range(2, 1000));
    a->Visit("roi_radius_factor", &roi_radius_factor, "ROI half size per ball radius [1]", Limits::Range(0, 50));
    a->Visit("roi_motion_factor", &roi_motion_factor, "ROI half size per predicted pixel motion [1]", Limits::Range(0, 20));
    a->Visit("lost_after", &lost_after, "ROI frames without the ball before a full search", Limits::Range(1, 1000));
    a->Visit("acquire_step", &acquire_step, "grid of the full-frame search [pixel]", Limits::Range(1, 32));
    a->Visit("max_seeds", &max_seeds, "blobs grown per full search", Limits::Range(1, 1000));
    a->Visit("static_px", &static_px, "slower blobs (per frame) are static [pixel]", Limits::Range(0, 100));
    a->Visit("max_jump_px", &max_jump_px, "largest image motion per frame of a blob seen moving [pixel]", Limits::Range(0, 10000));
    a->Visit("static_penalty", &static_penalty, "score factor of a static blob in a full search [1]", Limits::Range(0, 1));
    a->Visit("static_frames", &static_frames, "frames of a static track before it is dropped", Limits::Range(1, 100000));
    a->Visit("min_score", &min_score, "lowest score of a reported candidate [1]", Limits::Range(0, 1));
  }
};

}  // namespace ttbot::perception
