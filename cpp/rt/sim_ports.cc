#include "rt/sim_ports.h"

#include <algorithm>

#include "sim/imaging/racket_disc_mask.h"

namespace ttbot::rt {

const robot::ArmMeasurement& SimArm::Read() {
  m_.q = world_->arm().q;
  m_.qd = world_->arm().qd;
  return m_;
}

SimProjectedBallCameras::SimProjectedBallCameras(const sim::World* world, const std::vector<models::CameraConfig>& rig,
                                                 const PerceptionConfig& p, double ball_radius, uint64_t seed,
                                                 const sim::CameraFaultsConfig& faults)
    : world_(world), detections_(rig.size()), candidates_(rig.size()) {
  for (size_t c = 0; c < rig.size(); ++c) {
    const int i = static_cast<int>(c);
    cameras_.push_back(std::make_unique<sim::ProjectedBallCamera>(
        perception::CameraModel::FromConfig(rig[c]), ball_radius, p.projected, seed * 7919u + 101u * c + 17u,
        sim::BallCameraFaultPlan(faults, i, rig[c].fps), seed * 977u + 13u * c + 0xfa17u));
  }
}

bool SimProjectedBallCameras::Take(double now, bool, robot::BallFrameSet* out) {
  const sim::BallTruth& b = world_->ball();
  for (size_t c = 0; c < cameras_.size(); ++c) {
    const int n = cameras_[c]->Detect(now, b.state.pos, b.in_play, detections_[c].data(), robot::kMaxBallCandidates);
    candidates_[c] = {detections_[c].data(), n};
  }
  out->t = now;
  out->n_cameras = static_cast<int>(cameras_.size());
  out->candidates = candidates_.data();
  return true;
}

SimBallCameraImages::SimBallCameraImages(const sim::World* world, const std::vector<models::CameraConfig>& rig,
                                         const PerceptionConfig& p, const sim::WorldConfig& wc, uint64_t seed,
                                         const sim::CameraFaultsConfig& faults)
    : world_(world),
      frames_(rig, wc.table, wc.ball.nominal.radius, p.images, p.detector, wc.racket, p.racket.figure, faults,
              seed * 7u + 1u) {}

bool SimBallCameraImages::Take(double, bool wait, robot::BallFrameSet* out) {
  if (!frames_.Collect(wait)) return false;
  out->t = frames_.t();
  out->n_cameras = frames_.n_cameras();
  out->candidates = frames_.candidates();
  return true;
}

void SimBallCameraImages::Expose(double now, const Eigen::Vector2d* hints, const bool* hinted) {
  frames_.Submit(now, world_->ball(), world_->opponent_racket(), hints, hinted);
}

SimOpponentCameras::SimOpponentCameras(const sim::World* world, const std::vector<models::CameraConfig>& rig,
                                       const RacketPerceptionConfig& config, const sim::WorldConfig& wc, uint64_t seed,
                                       const sim::CameraFaultsConfig& faults)
    : world_(world), config_(config), racket_(wc.racket), rng_(seed), masks_(rig.size()) {
  for (size_t c = 0; c < rig.size(); ++c) {
    cameras_.push_back(perception::CameraModel::FromConfig(rig[c]));
    faults_.push_back(sim::OpponentCameraFaultPlan(faults, static_cast<int>(c)));
  }
  if (config_.source != RacketSource::kImages) return;
  for (size_t c = 0; c < rig.size(); ++c) {
    sim::OpponentImageConfig ic = config_.images;
    if (faults_[c].dead_from_s >= 0) ic.dead_after_s = std::min(ic.dead_after_s, faults_[c].dead_from_s);
    renderers_.push_back(
        std::make_unique<sim::OpponentCameraRenderer>(cameras_[c], wc.table, wc.racket, ic, seed * 31u + 7u * c + 1u));
  }
}

void SimOpponentCameras::SetScene(const sim::RacketState& racket, const Eigen::Vector3d& ball, bool ball_present) {
  racket_state_ = racket;
  ball_ = ball;
  ball_present_ = ball_present;
}

void SimOpponentCameras::Expose(double t) {
  t_ = t;
  if (world_) SetScene(world_->opponent_racket(), world_->ball().state.pos, world_->ball().in_play);
}

robot::OpponentFrame SimOpponentCameras::Read(int c) {
  robot::OpponentFrame f;
  if (!renderers_.empty()) {
    // The opponent's body is posed once per frame set (camera 0 is read first).
    if (c == 0) figure_ = sim::PoseOpponentFigure(racket_state_, racket_, config_.figure);
    const cv::Mat* image = nullptr;
    if (renderers_[c]->Render(t_, racket_state_, figure_, ball_present_ ? &ball_ : nullptr, &image)) {
      f.kind = robot::OpponentFrame::Kind::kImage;
      f.image = image;
    }
    return f;
  }
  sim::RacketDiscMaskOptions o;
  o.radius = racket_.radius;
  o.half_thickness = 0.0;  // racket pixels are the rubber's colour: the face, not the wooden edge
  o.vertex_noise_px = config_.vertex_noise_px;
  o.boundary_flip = config_.boundary_flip;
  o.false_pixels = config_.false_pixels;
  const bool dead = faults_[c].dead_from_s >= 0 && t_ >= faults_[c].dead_from_s;
  const bool dropped = rng_.Uniform01() < config_.drop_probability || dead;
  if (!dropped &&
      sim::RenderRacketDiscMask(cameras_[c], racket_state_.center, racket_state_.normal, o, &rng_, &masks_[c], &f.window)) {
    f.kind = robot::OpponentFrame::Kind::kRacketPixels;
    f.image = &masks_[c];
  }
  return f;
}

bool SimSensing::Sense(double now, robot::ExternalBallState* out) {
  const sim::BallTruth& b = world_->ball();
  if (!b.in_play) return false;
  const auto& s = config_;
  out->state = {};
  out->state.t = now;
  for (int i = 0; i < 3; ++i) {
    out->state.pos[i] = b.state.pos[i] + s.ball_position_sigma * rng_.Normal();
    out->state.vel[i] = b.state.vel[i] + s.ball_velocity_sigma * rng_.Normal();
  }
  out->position_sigma = s.ball_position_sigma;
  out->velocity_sigma = s.ball_velocity_sigma;
  out->flight_id = referee_ ? referee_->incoming_id() : b.flight_id;
  return true;
}

bool SimSensing::Sense(double now, robot::ExternalRacketPose* out) {
  const sim::RacketState& r = world_->opponent_racket();
  const auto& s = config_;
  out->t = now;
  out->center = r.center;
  out->velocity = r.velocity;
  Eigen::Vector3d n = r.normal;
  for (int i = 0; i < 3; ++i) {
    out->center[i] += s.racket_position_sigma * rng_.Normal();
    out->velocity[i] += s.racket_velocity_sigma * rng_.Normal();
    n[i] += s.racket_normal_sigma * rng_.Normal();
  }
  out->normal = n.normalized();
  return true;
}

}  // namespace ttbot::rt
