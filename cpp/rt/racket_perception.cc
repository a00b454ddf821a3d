#include "rt/racket_perception.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "imaging/racket_disc_mask.h"

namespace ttbot::rt {

RacketPerception::RacketPerception(const std::vector<world::CameraConfig>& rig,
                                   const std::vector<perception::CameraModel>& calibrated,
                                   const RacketPerceptionConfig& config, const world::TableConfig& table,
                                   const world::RacketGeometry& racket, double ball_radius, uint64_t seed)
    : config_(config), racket_(racket), ball_radius_(ball_radius), rng_(seed) {
  if (rig.size() != calibrated.size() || rig.empty())
    throw std::invalid_argument("RacketPerception: one calibration per opponent camera is needed");
  for (const auto& c : rig) true_cameras_.push_back(perception::CameraModel::FromConfig(c));
  calibrated_ = calibrated;
  config_.pose.blade_radius = racket.radius;
  estimator_ = std::make_unique<perception::RacketPoseEstimator>(calibrated.data(), static_cast<int>(calibrated.size()),
                                                                 config_.pose, seed ^ 0x9e3779b97f4a7c15ull);
  if (config_.source == "images") {
    const perception::RacketTrackerModel model = perception::LoadRacketTrackerModel(
        config_.tracker_model.empty() ? perception::DefaultRacketTrackerModelPath() : config_.tracker_model);
    for (size_t c = 0; c < rig.size(); ++c) {
      imaging::OpponentImageConfig ic = config_.images;
      if (static_cast<int>(c) == config_.dead_camera) ic.dead_after_s = 0.0;
      renderers_.push_back(std::make_unique<imaging::OpponentCameraRenderer>(true_cameras_[c], table, racket, ic,
                                                                             seed * 31u + 7u * c + 1u));
      trackers_.push_back(std::make_unique<perception::RacketCrfTracker>(model, rig[c].width, rig[c].height));
    }
  }
  masks_.resize(rig.size());
  views_.resize(rig.size());
  stage_ = std::make_unique<AsyncStage>("racket_cameras", [this] { Work(); });
}

bool RacketPerception::Submit(double t, const world::RacketState& racket, const Eigen::Vector3d& ball_pos,
                              bool ball_present, const Eigen::Vector3d* perceived_ball) {
  if (stage_->in_flight()) {
    ++dropped_;
    return false;
  }
  job_t_ = t;
  job_model_version_ = trackers_.empty() ? -1 : model_version_;  // [models pushed over LCM]
  job_racket_ = racket;
  job_ball_ = ball_pos;
  job_ball_present_ = ball_present;
  job_have_perceived_ball_ = perceived_ball != nullptr;
  if (perceived_ball) job_perceived_ball_ = *perceived_ball;
  return stage_->Submit();
}

bool RacketPerception::Collect(bool wait, perception::RacketPoseEstimate* estimate) {
  if (!stage_->Collect(wait)) return false;
  *estimate = job_estimate_;
  collected_model_version_ = job_model_version_;  // [models pushed over LCM]
  return true;
}

// [models pushed over LCM]
bool RacketPerception::SwapTrackers(std::vector<std::unique_ptr<perception::RacketCrfTracker>>* trackers,
                                    int64_t version) {
  if (stage_->in_flight() || trackers->size() != trackers_.size()) return false;
  for (std::size_t c = 0; c < trackers_.size(); ++c) (*trackers)[c]->ContinueFrom(*trackers_[c]);
  trackers_.swap(*trackers);  // pointers only: no allocation, and the old trackers are freed by the caller
  model_version_ = version;
  return true;
}

void RacketPerception::Work() {
  if (trackers_.empty()) ProjectedViews();
  else ImageViews();
  const int n = static_cast<int>(true_cameras_.size());
  estimator_->Estimate(job_t_, views_.data(), n, &job_estimate_);
  job_estimate_.t = job_t_;
  if (trackers_.empty()) return;
  if (job_estimate_.ok) job_estimate_.center -= racket_.half_thickness * job_estimate_.normal;
  // Repair: a tracker whose window left the racket is re-centred where the 3-D estimate projects.
  for (int c = 0; c < n; ++c) {
    Eigen::Vector2d px;
    if (views_[c].valid && estimator_->ViewAgreed(c)) continue;
    if (estimator_->ReprojectCenter(c, &px) && true_cameras_[c].InImage(px)) trackers_[c]->Repair(px);
  }
}

int RacketPerception::MaskOutBall(int c, const cv::Rect& window, cv::Mat* mask) const {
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

void RacketPerception::ImageViews() {
  const imaging::OpponentFigure figure = imaging::PoseOpponentFigure(job_racket_, racket_, config_.figure);
  const int n = static_cast<int>(true_cameras_.size());
  for (int c = 0; c < n; ++c) {
    perception::RacketView& v = views_[c];
    v.camera = c;
    v.valid = false;
    v.mask = nullptr;
    const cv::Mat* image = nullptr;
    if (!renderers_[c]->Render(job_t_, job_racket_, figure, job_ball_present_ ? &job_ball_ : nullptr, &image)) {
      trackers_[c]->Predict();  // no frame: the marginal diffuses
      continue;
    }
    trackers_[c]->Update(*image);
    int pixels = trackers_[c]->RacketMaskAround(*image, config_.mask_margin_px, &masks_[c], &v.window);
    if (job_have_perceived_ball_ && pixels > 0) pixels -= MaskOutBall(c, v.window, &masks_[c]);
    v.mask = &masks_[c];
    v.valid = pixels > 0 && trackers_[c]->confidence() >= config_.min_confidence;
  }
}

void RacketPerception::ProjectedViews() {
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
}

}  // namespace ttbot::rt
