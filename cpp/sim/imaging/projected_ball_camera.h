#pragma once
// The fast vision mode of DESIGN.md ("projects the truth to pixels with the same noise and dropout
// model"): a ball camera that does not render, but reports what a detector would — the true
// ball's projection with Gaussian pixel noise, missed detections, dropped frames, false blobs at
// random places and a camera that can die. For large sweeps; the image path is the default.

#include <cstdint>

#include "common/random.h"
#include "common/serialize.h"
#include "perception/ball_detection.h"
#include "perception/camera_model.h"

namespace ttbot::sim {

struct ProjectedBallConfig {
  double pixel_sigma = 0.25;      ///< centroid noise per axis [pixel]
  double miss_probability = 0.003;  ///< ball visible but not detected [1]
  double drop_probability = 0.002;  ///< whole frame lost [1]
  double false_blob_rate = 0.02;  ///< expected false candidates per frame [1]
  double dead_after_s = -1.0;     ///< the camera delivers nothing from this sim time on (< 0: never) [s];
                                  ///< set per camera by the system (perception.dead_ball_camera)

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
  ProjectedBallCamera(const perception::CameraModel& camera, double ball_radius, const ProjectedBallConfig& config,
                      uint64_t seed);

  /// Candidates of the frame at t (best first) into out[0..max_out); returns their number, or −1
  /// when the frame is dropped or the camera is dead. Allocation-free.
  int Detect(double t, const Eigen::Vector3d& ball_pos, bool ball_present, perception::BallDetection* out,
             int max_out);

 private:
  perception::CameraModel camera_;
  double radius_;
  ProjectedBallConfig config_;
  common::Rng rng_;
};

}  // namespace ttbot::sim
