#include "sim/imaging/camera_fault_state.h"

namespace ttbot::sim {

CameraFaultPlan BallCameraFaultPlan(const CameraFaultsConfig& f, int camera, double fps) {
  CameraFaultPlan p;
  if (CameraFaultsConfig::Has(f.dead_ball_cameras, camera)) p.dead_from_s = f.dead_from_s;
  if (CameraFaultsConfig::Has(f.frozen_ball_cameras, camera)) p.frozen_from_s = f.frozen_from_s;
  // A Poisson process of mean interval T sampled at the frame rate: a start per frame with 1/(T fps).
  if (f.drop_burst_interval_s > 0) p.burst_start_probability = std::min(1.0, 1.0 / (f.drop_burst_interval_s * fps));
  p.burst_frames = f.drop_burst_frames;
  p.false_blob_probability = f.false_blob_probability;
  return p;
}

CameraFaultPlan OpponentCameraFaultPlan(const CameraFaultsConfig& f, int camera) {
  CameraFaultPlan p;
  if (CameraFaultsConfig::Has(f.dead_opponent_cameras, camera)) p.dead_from_s = f.dead_from_s;
  return p;
}

CameraFaultState::Fate CameraFaultState::Next(double t, bool* has_blob, FalseBlob* blob) {
  *has_blob = false;
  // Every draw on every frame: one fault's stream does not depend on another's.
  const double u_burst = rng_.Uniform01(), u_blob = rng_.Uniform01();
  const double bu = rng_.Uniform01(), bv = rng_.Uniform01(), bz = rng_.Uniform01();
  if (plan_.dead_from_s >= 0 && t >= plan_.dead_from_s) return Fate::kDead;
  if (plan_.frozen_from_s >= 0 && t >= plan_.frozen_from_s) return Fate::kFrozen;
  if (burst_left_ == 0 && !after_burst_ && u_burst < plan_.burst_start_probability) burst_left_ = plan_.burst_frames;
  after_burst_ = false;
  if (burst_left_ > 0) {
    after_burst_ = --burst_left_ == 0;
    ++burst_dropped_;
    return Fate::kBurst;
  }
  if (u_blob < plan_.false_blob_probability) {
    *has_blob = true;
    *blob = {bu, bv, kBlobNearM + bz * (kBlobFarM - kBlobNearM)};
    ++blobs_;
  }
  return Fate::kDeliver;
}

}  // namespace ttbot::sim
