#pragma once
// The fast vision mode of DESIGN.md ("projects the truth to pixels with the same noise and dropout
// model"): a ball camera that does not render, but reports what a detector would — the true
// ball's projection with Gaussian pixel noise, missed detections, dropped frames, false blobs at
// random places — and the faults of the world (imaging/camera_fault_state.h: dead, frozen, bursts
// of dropped frames, ball-like false blobs). For large sweeps; the image path is the default.

#include <array>
#include <cstdint>

#include "common/random.h"
#include "common/serialize.h"
#include "perception/ball_detection.h"
#include "perception/camera_model.h"
#include "sim/imaging/camera_fault_state.h"

namespace ttbot::sim {

struct ProjectedBallConfig {
  double pixel_sigma = 0.25;      ///< centroid noise per axis [pixel]
  double miss_probability = 0.003;  ///< ball visible but not detected [1]
  double drop_probability = 0.002;  ///< whole frame lost [1]
  double false_blob_rate = 0.02;  ///< expected false candidates per frame [1]

  template <class A> void Serialize(A* a) {
    using common::Limits;
    a->Visit("pixel_sigma", &pixel_sigma, "centroid noise per axis [pixel]", Limits::Range(0, 20));
    a->Visit("miss_probability", &miss_probability, "probability of missing a visible ball [1]", Limits::Range(0, 1));
    a->Visit("drop_probability", &drop_probability, "probability of a dropped frame [1]", Limits::Range(0, 1));
    a->Visit("false_blob_rate", &false_blob_rate, "expected false candidates per frame [1]", Limits::Range(0, 10));
  }
};

class ProjectedBallCamera {
 public:
  static constexpr int kMaxRepeated = 8;  ///< candidates a frozen camera repeats

  /// `faults`: this camera's faults (none by default), drawn from their own stream `fault_seed`.
  ProjectedBallCamera(const perception::CameraModel& camera, double ball_radius, const ProjectedBallConfig& config,
                      uint64_t seed, const CameraFaultPlan& faults = {}, uint64_t fault_seed = 0);

  /// Candidates of the frame at t (best first) into out[0..max_out); returns their number, or −1
  /// when the frame is dropped or the camera is dead. A frozen camera returns its last delivered
  /// frame's candidates. Allocation-free.
  int Detect(double t, const Eigen::Vector3d& ball_pos, bool ball_present, perception::BallDetection* out,
             int max_out);

  const CameraFaultState& faults() const { return faults_; }

 private:
  perception::CameraModel camera_;
  double radius_;
  ProjectedBallConfig config_;
  common::Rng rng_;
  CameraFaultState faults_;
  std::array<perception::BallDetection, kMaxRepeated> last_{};  // the last delivered frame
  int n_last_ = -1;
};

}  // namespace ttbot::sim
