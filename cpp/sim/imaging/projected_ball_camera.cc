#include "sim/imaging/projected_ball_camera.h"

#include <algorithm>
#include <cmath>

namespace ttbot::sim {

ProjectedBallCamera::ProjectedBallCamera(const perception::CameraModel& camera, double ball_radius,
                                         const ProjectedBallConfig& config, uint64_t seed,
                                         const CameraFaultPlan& faults, uint64_t fault_seed)
    : camera_(camera), radius_(ball_radius), config_(config), rng_(seed), faults_(faults, fault_seed) {}

int ProjectedBallCamera::Detect(double t, const Eigen::Vector3d& ball_pos, bool ball_present,
                                perception::BallDetection* out, int max_out) {
  // Every draw happens on every frame, so that one camera's stream does not depend on the scene.
  const double u_drop = rng_.Uniform01(), u_miss = rng_.Uniform01();
  const double nu = rng_.Normal(), nv = rng_.Normal();
  const double u_false = rng_.Uniform01();
  const double fu = rng_.Uniform01(), fv = rng_.Uniform01();
  bool has_blob = false;
  FalseBlob blob;
  const CameraFaultState::Fate fate = faults_.Next(t, &has_blob, &blob);
  if (fate == CameraFaultState::Fate::kDead || fate == CameraFaultState::Fate::kBurst) return -1;
  if (fate == CameraFaultState::Fate::kFrozen) {
    if (n_last_ < 0) return -1;  // frozen before its first frame: nothing to repeat
    const int n = std::min(n_last_, max_out);
    std::copy(last_.begin(), last_.begin() + n, out);
    return n;
  }
  if (u_drop < config_.drop_probability) return -1;
  int n = 0;
  Eigen::Vector2d px;
  if (ball_present && max_out > 0 && camera_.Project(ball_pos, &px) && camera_.InImage(px, 2.0) &&
      u_miss >= config_.miss_probability) {
    const Eigen::Vector3d c = camera_.R * ball_pos + camera_.t;
    out[n].pixel = px + config_.pixel_sigma * Eigen::Vector2d(nu, nv);
    out[n].radius_px = camera_.fx * radius_ / c.z();
    out[n].score = 0.9;
    ++n;
  }
  // One false blob with probability false_blob_rate (rates > 1 are capped at one per frame).
  if (n < max_out && u_false < std::min(config_.false_blob_rate, 1.0)) {
    out[n].pixel = Eigen::Vector2d(fu * (camera_.width - 1), fv * (camera_.height - 1));
    out[n].radius_px = 3.0;
    out[n].score = 0.5;
    ++n;
  }
  // The fault's blob looks like a ball: a ball's size at its depth, and the ball's score.
  if (has_blob && n < max_out) {
    out[n].pixel = Eigen::Vector2d(blob.u * (camera_.width - 1), blob.v * (camera_.height - 1));
    out[n].radius_px = camera_.fx * radius_ / blob.depth_m;
    out[n].score = 0.9;
    ++n;
  }
  n_last_ = std::min(n, kMaxRepeated);
  std::copy(out, out + n_last_, last_.begin());
  return n;
}

}  // namespace ttbot::sim
