#pragma once
// Faults of the world's cameras (issue 13, "Faults of the world"): the config section `faults`.
// They are what the simulated hardware does; the robot's code never reads them. Each works in
// both ball vision modes (rendered images and the fast vision mode, `perception.ball_source:
// projected`) unless said otherwise:
//
//   dead_ball_cameras, dead_opponent_cameras   these cameras deliver no frame from dead_from_s on.
//   false_blob_probability p   in every frame of every ball camera, independently, with probability p
//                        one false ball-like blob appears at a uniformly random pixel: "5 % false blobs
//                        per frame" is p = 0.05 per camera frame (a frame set of 4 cameras then holds
//                        at least one with probability 1 − 0.95⁴ ≈ 19 %). Ball-like: the ball's colour and
//                        shading, and the size of a ball at a depth uniform in [2, 5] m (the rig's
//                        cameras see the play volume from 2–5 m). Images: drawn in front of the scene;
//                        the detector finds it only if it looks there (a tracking detector searches its
//                        region of interest). Projected: one more detection, scored as the ball's. On
//                        top of what the scene already holds (static distractors; the projected
//                        mode's own perception.projected.false_blob_rate).
//   drop_burst_interval_s T    every ball camera drops drop_burst_frames consecutive frames in bursts
//                        that start as a Poisson process of mean interval T (per frame probability
//                        1/(T · fps), fps the rig's rate); a burst starts only after a delivered frame,
//                        so bursts never merge (0: none).
//   frozen_ball_cameras        from frozen_from_s on these cameras deliver their last frame again and
//                        again, with new timestamps (images: the identical buffer; projected: the same
//                        detections).
//   miscalibrated_ball_camera  perception's calibration of this camera (the file of
//                        perception.calibration_dir or the rig's) is moved rigidly: its optical centre by
//                        miscalibration_offset_m and its orientation by the rotation vector
//                        miscalibration_rotation_deg, both in the camera's own frame (x right, y down,
//                        z along the optical axis): believed centre C' = C + Rᵀ o, believed axes
//                        R'ᵀ = Rᵀ Exp(w) (sim/imaging/miscalibration.h). The default, o = [0.01, 0, 0] m
//                        and w = [0, 0.5, 0] deg: the believed camera sits 1 cm to its right and every
//                        ray perception casts through a pixel is turned 0.5° to the camera's right
//                        (about its image's downward axis; ~3.6 px at the rig's f = 416 px). The
//                        renderer keeps the true camera.
//
// Bursts, frozen cameras, false blobs and miscalibration are of the ball cameras (what the launcher
// and rally return rates depend on); of the opponent cameras only death is modelled.

#include <algorithm>
#include <array>
#include <stdexcept>
#include <string>
#include <vector>

#include "common/serialize.h"

namespace ttbot::sim {

struct CameraFaultsConfig {
  std::vector<int> dead_ball_cameras;      ///< ball cameras that deliver nothing from dead_from_s on
  std::vector<int> dead_opponent_cameras;  ///< opponent cameras that deliver nothing from dead_from_s on
  double dead_from_s = 0.0;                ///< [s] sim time
  double false_blob_probability = 0.0;     ///< per ball camera frame [1]
  double drop_burst_interval_s = 0.0;      ///< mean time between burst starts per ball camera, 0: no bursts [s]
  int drop_burst_frames = 10;              ///< frames dropped per burst
  std::vector<int> frozen_ball_cameras;    ///< ball cameras that repeat their last frame from frozen_from_s on
  double frozen_from_s = 0.0;              ///< [s] sim time
  int miscalibrated_ball_camera = -1;      ///< whose calibration perception gets moved (−1: none)
  std::array<double, 3> miscalibration_offset_m = {0.01, 0.0, 0.0};      ///< optical centre, camera frame [m]
  std::array<double, 3> miscalibration_rotation_deg = {0.0, 0.5, 0.0};   ///< rotation vector, camera frame [deg]

  static bool Has(const std::vector<int>& cameras, int c) {
    return std::find(cameras.begin(), cameras.end(), c) != cameras.end();
  }

  void Check() const {
    for (const auto* list : {&dead_ball_cameras, &dead_opponent_cameras, &frozen_ball_cameras})
      for (const int c : *list)
        if (c < 0 || c > 7) throw std::invalid_argument("faults: a camera index must be in [0, 7]");
    if (!(false_blob_probability >= 0 && false_blob_probability <= 1))
      throw std::invalid_argument("faults.false_blob_probability must be in [0, 1]");
    if (drop_burst_frames < 1) throw std::invalid_argument("faults.drop_burst_frames must be >= 1");
  }
  /// Indices against the rig's camera counts (the loader does not know the rig).
  void CheckAgainstRig(int n_ball, int n_opponent) const {
    auto check = [](const std::vector<int>& cams, int n, const char* key) {
      for (const int c : cams)
        if (c >= n) throw std::invalid_argument(std::string("faults.") + key + ": camera " + std::to_string(c) +
                                                " does not exist (the rig has " + std::to_string(n) + ")");
    };
    check(dead_ball_cameras, n_ball, "dead_ball_cameras");
    check(frozen_ball_cameras, n_ball, "frozen_ball_cameras");
    check(dead_opponent_cameras, n_opponent, "dead_opponent_cameras");
    if (miscalibrated_ball_camera >= n_ball)
      throw std::invalid_argument("faults.miscalibrated_ball_camera: camera " + std::to_string(miscalibrated_ball_camera) +
                                  " does not exist (the rig has " + std::to_string(n_ball) + ")");
  }

  template <class A> void Serialize(A* a) {
    using common::Limits;
    a->Visit("dead_ball_cameras", &dead_ball_cameras, "ball cameras that deliver nothing from dead_from_s on", Limits::Range(0, 7));
    a->Visit("dead_opponent_cameras", &dead_opponent_cameras, "opponent cameras that deliver nothing from dead_from_s on",
             Limits::Range(0, 7));
    a->Visit("dead_from_s", &dead_from_s, "sim time at which the dead cameras die [s]", Limits::Range(0, 1e9));
    a->Visit("false_blob_probability", &false_blob_probability,
             "probability that a ball camera frame holds one false ball-like blob [1]", Limits::Range(0, 1));
    a->Visit("drop_burst_interval_s", &drop_burst_interval_s,
             "mean time between bursts of dropped frames per ball camera, 0: none [s]", Limits::Range(0, 1e9));
    a->Visit("drop_burst_frames", &drop_burst_frames, "consecutive frames a burst drops", Limits::Range(1, 100000));
    a->Visit("frozen_ball_cameras", &frozen_ball_cameras, "ball cameras that repeat their last frame from frozen_from_s on",
             Limits::Range(0, 7));
    a->Visit("frozen_from_s", &frozen_from_s, "sim time at which the frozen cameras freeze [s]", Limits::Range(0, 1e9));
    a->Visit("miscalibrated_ball_camera", &miscalibrated_ball_camera,
             "ball camera whose calibration perception gets moved (-1: none)", Limits::Range(-1, 7));
    a->Visit("miscalibration_offset_m", &miscalibration_offset_m,
             "the believed optical centre minus the true one, camera frame (x right, y down, z forward) [m]",
             Limits::Range(-1, 1));
    a->Visit("miscalibration_rotation_deg", &miscalibration_rotation_deg,
             "rotation vector from the true to the believed camera orientation, camera frame [deg]", Limits::Range(-30, 30));
  }
};

}  // namespace ttbot::sim
