#include "robot/racket_tracking.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "common/yaml_archive.h"
#include "perception/racket_tracker_model.h"

namespace ttbot::robot {

RacketTracking::RacketTracking(OpponentCameraPort* cameras, const std::vector<perception::CameraModel>& calibrated,
                               const RacketTrackingConfig& config, const models::RacketGeometry& racket,
                               double ball_radius, uint64_t seed)
    : cameras_(cameras), config_(config), racket_(racket), ball_radius_(ball_radius), calibrated_(calibrated) {
  if (!cameras_ || cameras_->num_cameras() != static_cast<int>(calibrated.size()) || calibrated.empty())
    throw std::invalid_argument("RacketTracking: one calibration per opponent camera is needed");
  config_.pose.blade_radius = racket.radius;
  estimator_ = std::make_unique<perception::RacketPoseEstimator>(calibrated.data(), static_cast<int>(calibrated.size()),
                                                                 config_.pose, seed ^ 0x9e3779b97f4a7c15ull);
  if (cameras_->delivers_images()) {
    const std::string path =
        config_.tracker_model.empty() ? perception::DefaultRacketTrackerModelPath() : config_.tracker_model;
    perception::RacketTrackerModel model;
    try {
      model = perception::LoadRacketTrackerModel(path);
    } catch (const std::exception& e) {  // this part's config is the section perception.racket
      throw common::ConfigError(std::string("perception.racket.tracker_model: ") + e.what());
    }
    for (const auto& cam : calibrated_)
      trackers_.push_back(std::make_unique<perception::RacketCrfTracker>(model, cam.width, cam.height));
  }
  masks_.resize(calibrated.size());
  views_.resize(calibrated.size());
  stage_ = std::make_unique<common::AsyncStage>("racket_cameras", [this] { Work(); });
}

bool RacketTracking::Submit(double t, const Eigen::Vector3d* perceived_ball) {
  if (stage_->in_flight()) {
    ++dropped_;
    return false;
  }
  cameras_->Expose(t);
  job_t_ = t;
  job_model_version_ = trackers_.empty() ? -1 : model_version_;
  job_have_perceived_ball_ = perceived_ball != nullptr;
  if (perceived_ball) job_perceived_ball_ = *perceived_ball;
  return stage_->Submit();
}

bool RacketTracking::Collect(bool wait, perception::RacketPoseEstimate* estimate) {
  if (!stage_->Collect(wait)) return false;
  *estimate = job_estimate_;
  collected_model_version_ = job_model_version_;
  return true;
}

bool RacketTracking::SwapTrackers(std::vector<std::unique_ptr<perception::RacketCrfTracker>>* trackers,
                                  int64_t version) {
  if (stage_->in_flight() || trackers->size() != trackers_.size()) return false;
  for (std::size_t c = 0; c < trackers_.size(); ++c) (*trackers)[c]->ContinueFrom(*trackers_[c]);
  trackers_.swap(*trackers);  // pointers only: no allocation, and the old trackers are freed by the caller
  model_version_ = version;
  return true;
}

void RacketTracking::Work() {
  const int n = static_cast<int>(calibrated_.size());
  const bool images = !trackers_.empty();
  for (int c = 0; c < n; ++c) {
    perception::RacketView& v = views_[c];
    v.camera = c;
    v.valid = false;
    v.mask = nullptr;
    const OpponentFrame f = cameras_->Read(c);
    if (f.kind == OpponentFrame::Kind::kRacketPixels) {
      v.mask = f.image;
      v.window = f.window;
      v.valid = true;
      continue;
    }
    if (!images) continue;
    if (f.kind != OpponentFrame::Kind::kImage) {
      trackers_[c]->Predict();  // no frame: the marginal diffuses
      continue;
    }
    trackers_[c]->Update(*f.image);
    int pixels = trackers_[c]->RacketMaskAround(*f.image, config_.mask_margin_px, &masks_[c], &v.window);
    if (job_have_perceived_ball_ && pixels > 0) pixels -= MaskOutBall(c, v.window, &masks_[c]);
    v.mask = &masks_[c];
    v.valid = pixels > 0 && trackers_[c]->confidence() >= config_.min_confidence;
  }
  estimator_->Estimate(job_t_, views_.data(), n, &job_estimate_);
  job_estimate_.t = job_t_;
  if (!images) return;
  if (job_estimate_.ok) job_estimate_.center -= racket_.half_thickness * job_estimate_.normal;
  // Repair: a tracker whose window left the racket is re-centred where the 3-D estimate projects.
  for (int c = 0; c < n; ++c) {
    Eigen::Vector2d px;
    if (views_[c].valid && estimator_->ViewAgreed(c)) continue;
    if (estimator_->ReprojectCenter(c, &px) && calibrated_[c].InImage(px)) trackers_[c]->Repair(px);
  }
}

int RacketTracking::MaskOutBall(int c, const cv::Rect& window, cv::Mat* mask) const {
  const perception::CameraModel& cam = calibrated_[c];
  Eigen::Vector2d px;
  if (!cam.Project(job_perceived_ball_, &px)) return 0;
  const double z = (cam.R * job_perceived_ball_ + cam.t).z();
  const double r = cam.fx * ball_radius_ / z + config_.ball_mask_margin_px;
  const int x0 = std::max(0, static_cast<int>(std::floor(px.x() - r)) - window.x);
  const int x1 = std::min(window.width - 1, static_cast<int>(std::ceil(px.x() + r)) - window.x);
  const int y0 = std::max(0, static_cast<int>(std::floor(px.y() - r)) - window.y);
  const int y1 = std::min(window.height - 1, static_cast<int>(std::ceil(px.y() + r)) - window.y);
  int removed = 0;
  for (int y = y0; y <= y1; ++y)
    for (int x = x0; x <= x1; ++x) {
      const double dx = x + window.x - px.x(), dy = y + window.y - px.y();
      uint8_t& m = mask->at<uint8_t>(y, x);
      if (m && dx * dx + dy * dy <= r * r) m = 0, ++removed;
    }
  return removed;
}

}  // namespace ttbot::robot
