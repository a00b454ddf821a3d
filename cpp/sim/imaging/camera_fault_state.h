#pragma once
// One camera's faults, frame by frame (the config: sim/imaging/camera_faults.h). Both ball camera
// kinds ask it what becomes of each frame before they make it — the renderer
// (imaging/ball_camera_renderer.h) and the fast vision mode (imaging/projected_ball_camera.h) — so
// a fault means the same in both. Its random stream is its own: with no fault configured the
// cameras' streams, and so every clean figure, are those of a build without faults.
//
//   Next(t):  dead     t ≥ dead_from_s ≥ 0: no frame
//             frozen   t ≥ frozen_from_s ≥ 0: the last delivered frame again
//             burst    in a burst of dropped frames: no frame. Outside one, a burst starts at this
//                      frame with probability burst_start_probability if the previous frame was
//                      not in a burst, and covers it and the next burst_frames − 1 frames
//             deliver  a new frame, with a false blob with probability false_blob_probability
// Allocation-free.

#include <cstdint>

#include "common/random.h"
#include "sim/imaging/camera_faults.h"

namespace ttbot::sim {

/// The faults of one camera, resolved from the `faults` section.
struct CameraFaultPlan {
  double dead_from_s = -1.0;              ///< < 0: never [s]
  double frozen_from_s = -1.0;            ///< < 0: never [s]
  double burst_start_probability = 0.0;   ///< per frame outside a burst [1]
  int burst_frames = 10;
  double false_blob_probability = 0.0;    ///< per delivered frame [1]
};

/// Ball camera `camera` of a rig running at `fps` [Hz].
CameraFaultPlan BallCameraFaultPlan(const CameraFaultsConfig& faults, int camera, double fps);
/// Opponent camera `camera` (death only).
CameraFaultPlan OpponentCameraFaultPlan(const CameraFaultsConfig& faults, int camera);

/// A false ball-like blob: where, as fractions of the image's width and height in [0, 1), and
/// the depth [m] of the ball whose size it has.
struct FalseBlob {
  double u = 0, v = 0, depth_m = 0;
};

class CameraFaultState {
 public:
  static constexpr double kBlobNearM = 2.0, kBlobFarM = 5.0;  ///< the play volume's depths from the rig's cameras

  enum class Fate { kDeliver, kDead, kFrozen, kBurst };

  CameraFaultState(const CameraFaultPlan& plan, uint64_t seed) : plan_(plan), rng_(seed) {}

  /// The fate of the frame at t; with kDeliver, *blob is set when it holds a false blob.
  Fate Next(double t, bool* has_blob, FalseBlob* blob);

  const CameraFaultPlan& plan() const { return plan_; }
  int64_t burst_frames_dropped() const { return burst_dropped_; }
  int64_t false_blobs() const { return blobs_; }

 private:
  CameraFaultPlan plan_;
  common::Rng rng_;
  int burst_left_ = 0;       // frames of the current burst still to drop
  bool after_burst_ = false; // the previous frame was a burst's last
  int64_t burst_dropped_ = 0;
  int64_t blobs_ = 0;
};

}  // namespace ttbot::sim
