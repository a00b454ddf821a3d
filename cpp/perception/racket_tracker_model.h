#pragma once
// The parameters of the racket CRF tracker (perception/racket_crf_tracker.h), as learnt by
// `ttbot train-racket` (python/ttbot/perception/train_racket.py) and loaded by ttbot-rt.
//
// Configurations θ are the top-left corners of a window_px × window_px sub-window on a grid of
// step_px in the image (Wang et al., IROS 2011, §III-A). The chain's score is
//   Σ_t α·f(I_t, θ_t) + Σ_t β·g(θ_t − θ_{t−1}),
//   f(I, θ)  = normalised K-bin colour histogram of the window at θ (palette: color_palette.h),
//   g(d)     = (d_x², d_y²) with d in grid steps, |d_x|, |d_y| ≤ max_displacement_px / step_px
//              (larger displacements have probability zero).
// A pixel is "racket" when α[bin(pixel)] ≥ colour_threshold.
//
// File: YAML (common/yaml_archive.h), one key per field below; unknown keys and out-of-range
// values are errors naming the file and the key. The default model ships as
// config/racket_tracker.yaml (installed as ttbot/config/ and share/ttbot/racket_tracker.yaml;
// DefaultRacketTrackerModelPath()). On the wire: wire/racket_tracker_model_message.h.

#include <array>
#include <string>
#include <vector>

#include "common/serialize.h"

namespace ttbot::perception {

struct RacketTrackerModel {
  std::vector<std::array<double, 3>> palette;  ///< K colour centres (h [deg], s, v)
  std::vector<double> alpha;                   ///< K unary weights
  std::array<double, 2> beta = {-0.05, -0.05}; ///< pairwise weights of (d_x², d_y²) [1/step²]
  int window_px = 32;
  int step_px = 4;
  int max_displacement_px = 32;
  double colour_threshold = 0.0;
  double confidence_radius_px = 8.0;

  template <class A> void Serialize(A* a) {
    using common::Limits;
    a->Visit("palette", &palette, "K colour bin centres, (h [deg], s, v) of HSV", Limits::Range(-720, 720));
    a->Visit("alpha", &alpha, "unary weight of each colour bin (alpha . histogram)", Limits::Range(-1e4, 1e4));
    a->Visit("beta", &beta, "pairwise weights of (dx^2, dy^2), displacement in grid steps", Limits::Range(-1e4, 1e4));
    a->Visit("window_px", &window_px, "side of the square sub-window [pixel]", Limits::Range(4, 256));
    a->Visit("step_px", &step_px, "grid step of the configurations [pixel]", Limits::Range(1, 64));
    a->Visit("max_displacement_px", &max_displacement_px, "largest window motion between frames, per axis [pixel]",
             Limits::Range(0, 512));
    a->Visit("colour_threshold", &colour_threshold, "racket pixel when alpha[bin] >= this", Limits::Range(-1e4, 1e4));
    a->Visit("confidence_radius_px", &confidence_radius_px,
             "confidence = marginal mass within this distance of the MAP window, per axis [pixel]",
             Limits::Range(0, 512));
  }

  int bins() const { return static_cast<int>(palette.size()); }
  int window_cells() const { return window_px / step_px; }
  int max_displacement_cells() const { return max_displacement_px / step_px; }

  /// Invariants across fields; std::invalid_argument naming the field.
  void Check() const;
};

RacketTrackerModel LoadRacketTrackerModel(const std::string& path);  ///< common::ConfigError naming file and key
void SaveRacketTrackerModel(const std::string& path, const RacketTrackerModel& model);

/// The shipped model, racket_tracker.yaml, where the running code finds its shipped files
/// (common/shipped_file.h: the Python package's config/, or <prefix>/share/ttbot/ beside the
/// binary's bin/); std::runtime_error naming the places looked in when it is in none.
std::string DefaultRacketTrackerModelPath();

}  // namespace ttbot::perception
