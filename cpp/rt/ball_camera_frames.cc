#include "rt/ball_camera_frames.h"

#include <stdexcept>

namespace ttbot::rt {

BallCameraFrames::BallCameraFrames(const std::vector<models::CameraConfig>& rig, const models::TableConfig& table,
                                   double ball_radius, const sim::BallImageConfig& images,
                                   const perception::BallDetectorConfig& detector, const models::RacketGeometry& racket,
                                   const sim::OpponentFigureConfig& figure, const sim::CameraFaultsConfig& faults,
                                   uint64_t seed)
    : n_(static_cast<int>(rig.size())), racket_(racket), figure_(figure) {
  if (n_ < 2 || n_ > kMaxCameras) throw std::invalid_argument("BallCameraFrames: 2 to 8 ball cameras are needed");
  for (int c = 0; c < n_; ++c) {
    renderers_.push_back(std::make_unique<sim::BallCameraRenderer>(
        perception::CameraModel::FromConfig(rig[c]), table, ball_radius, images, seed * 131u + 17u * c + 5u,
        sim::BallCameraFaultPlan(faults, c, rig[c].fps), seed * 977u + 13u * c + 0xfa17u));
    detectors_.push_back(std::make_unique<perception::BallDetector>(detector, rig[c].width, rig[c].height));
  }
  stage_ = std::make_unique<common::AsyncStage>("ball_cameras", [this] { Work(); });
}

bool BallCameraFrames::Submit(double t, const sim::BallTruth& ball, const sim::RacketState& opponent_racket,
                              const Eigen::Vector2d* hints, const bool* hinted) {
  if (stage_->in_flight()) return false;
  job_t_ = t;
  job_ball_ = ball;
  job_racket_ = opponent_racket;
  for (int c = 0; c < n_; ++c) {
    job_hinted_[c] = hinted[c];
    job_hints_[c] = hints[c];
  }
  return stage_->Submit();
}

bool BallCameraFrames::Collect(bool wait) { return stage_->Collect(wait); }

void BallCameraFrames::Work() {
  const sim::OpponentFigure figure = sim::PoseOpponentFigure(job_racket_, racket_, figure_);
  for (int c = 0; c < n_; ++c) {
    const cv::Mat* image = nullptr;
    // Balls out of play are taken away (a lab's ball rolls off); the cameras see only live ones.
    if (!renderers_[c]->Render(job_t_, job_ball_.state.pos, job_ball_.state.vel, job_ball_.in_play, &figure,
                               &job_racket_, &image) ||
        image == nullptr) {
      out_[c] = {detections_[c].data(), -1};
      continue;
    }
    if (job_hinted_[c]) detectors_[c]->Hint(job_hints_[c], 3.0);
    const int n = detectors_[c]->Detect(*image, detections_[c].data(), kMaxCandidates);
    out_[c] = {detections_[c].data(), n};
  }
}

}  // namespace ttbot::rt
