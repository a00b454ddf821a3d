#include "rt/racket_perception.h"

#include <stdexcept>

#include "imaging/racket_disc_mask.h"

namespace ttbot::rt {

RacketPerception::RacketPerception(const std::vector<world::CameraConfig>& rig,
                                   const std::vector<perception::CameraModel>& calibrated,
                                   const RacketPerceptionConfig& config, const world::RacketGeometry& racket,
                                   uint64_t seed)
    : config_(config), racket_(racket), rng_(seed) {
  if (rig.size() != calibrated.size() || rig.empty())
    throw std::invalid_argument("RacketPerception: one calibration per opponent camera is needed");
  for (const auto& c : rig) true_cameras_.push_back(perception::CameraModel::FromConfig(c));
  config_.pose.blade_radius = racket.radius;
  estimator_ = std::make_unique<perception::RacketPoseEstimator>(calibrated.data(), static_cast<int>(calibrated.size()),
                                                                 config_.pose, seed ^ 0x9e3779b97f4a7c15ull);
  masks_.resize(rig.size());
  views_.resize(rig.size());
  stage_ = std::make_unique<AsyncStage>("racket_cameras", [this] { Work(); });
}

bool RacketPerception::Submit(double t, const world::RacketState& racket) {
  if (stage_->in_flight()) {
    ++dropped_;
    return false;
  }
  job_t_ = t;
  job_racket_ = racket;
  return stage_->Submit();
}

bool RacketPerception::Collect(bool wait, perception::RacketPoseEstimate* estimate) {
  if (!stage_->Collect(wait)) return false;
  *estimate = job_estimate_;
  return true;
}

void RacketPerception::Work() {
  imaging::RacketDiscMaskOptions o;
  o.radius = racket_.radius;
  o.half_thickness = 0.0;  // racket pixels are the rubber's colour: the face, not the wooden edge
  o.vertex_noise_px = config_.vertex_noise_px;
  o.boundary_flip = config_.boundary_flip;
  o.false_pixels = config_.false_pixels;
  const int n = static_cast<int>(true_cameras_.size());
  for (int c = 0; c < n; ++c) {
    perception::RacketView& v = views_[c];
    v.camera = c;
    const bool dropped = rng_.Uniform01() < config_.drop_probability || c == config_.dead_camera;
    v.valid = !dropped && imaging::RenderRacketDiscMask(true_cameras_[c], job_racket_.center, job_racket_.normal, o,
                                                         &rng_, &masks_[c], &v.window);
    v.mask = v.valid ? &masks_[c] : nullptr;
  }
  estimator_->Estimate(job_t_, views_.data(), n, &job_estimate_);
  job_estimate_.t = job_t_;
}

}  // namespace ttbot::rt
