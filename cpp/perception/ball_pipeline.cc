#include "perception/ball_pipeline.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace ttbot::perception {

BallPipeline::BallPipeline(const CameraModel* cameras, int n_cameras, const BallPipelineConfig& config)
    : config_(config), triangulator_(cameras, n_cameras, config.triangulation), filter_(config.filter) {}

bool BallPipeline::PredictedPosition(double t, Eigen::Vector3d* pos) const {
  BallEstimate e;
  if (filter_.status() != BallFilter::Status::kTracking || t < filter_.time() || !filter_.Predict(t, &e)) return false;
  *pos = e.pos;
  return true;
}

bool BallPipeline::PredictPixel(int camera, double t, Eigen::Vector2d* pixel) const {
  Eigen::Vector3d pos;
  return PredictedPosition(t, &pos) && triangulator_.camera(camera).Project(pos, pixel);
}

void BallPipeline::PredictPixels(double t, int n, Eigen::Vector2d* pixels, bool* ok) const {
  Eigen::Vector3d pos;
  const bool have = PredictedPosition(t, &pos);
  for (int c = 0; c < n; ++c) ok[c] = have && triangulator_.camera(c).Project(pos, &pixels[c]);
}

bool BallPipeline::Choose(double t, const CameraCandidates* candidates) {
  const int nc = triangulator_.n_cameras();
  Eigen::Vector3d predicted;
  bool have_prediction = false;
  if (filter_.status() == BallFilter::Status::kTracking && t > filter_.time()) {
    BallEstimate e;
    have_prediction = filter_.Predict(t, &e);
    predicted = e.pos;
  }
  have_prediction_ = have_prediction;
  prediction_ = predicted;
  int n = 0;
  for (int c = 0; c < nc; ++c) {
    const CameraCandidates& cc = candidates[c];
    if (cc.n <= 0) continue;
    int pick = -1;
    Eigen::Vector2d px;
    if (have_prediction && triangulator_.camera(c).Project(predicted, &px)) {
      double best = config_.association_px;
      for (int k = 0; k < cc.n; ++k) {
        if (cc.detections[k].score < config_.min_score) continue;
        const double d = (cc.detections[k].pixel - px).norm();
        if (d < best) best = d, pick = k;
      }
    }
    if (pick < 0) {
      double best = -1;
      for (int k = 0; k < cc.n; ++k)
        if (cc.detections[k].score >= config_.min_score && cc.detections[k].score > best)
          best = cc.detections[k].score, pick = k;
    }
    if (pick < 0) continue;
    obs_[n].camera = c;
    obs_[n].pixel = cc.detections[pick].pixel;
    ++n;
  }
  if (n < config_.triangulation.min_views) return false;
  if (triangulator_.Solve(obs_.data(), n, &result_.point)) {
    result_.camera_mask = 0;
    for (int i = 0; i < n; ++i)
      if (result_.point.inlier[i]) result_.camera_mask |= 1 << obs_[i].camera;
    return true;
  }
  return SearchCombinations(candidates);
}

bool BallPipeline::SearchCombinations(const CameraCandidates* candidates) {
  // Odometer over (candidate index + 1) per camera; 0 = camera left out.
  const int nc = triangulator_.n_cameras();
  std::array<int, kMaxCameras> limit{}, idx{};
  for (int c = 0; c < nc; ++c) limit[c] = candidates[c].n > 0 ? std::min(candidates[c].n, config_.max_candidates) : 0;
  TriangulationResult best, trial;
  int best_mask = 0;
  std::array<Observation, kMaxCameras> o{};
  while (true) {
    int n = 0;
    for (int c = 0; c < nc; ++c) {
      if (idx[c] == 0) continue;
      const BallDetection& d = candidates[c].detections[idx[c] - 1];
      if (d.score < config_.min_score) { n = -100; break; }
      o[n].camera = c;
      o[n].pixel = d.pixel;
      ++n;
    }
    if (n >= config_.triangulation.min_views && triangulator_.Solve(o.data(), n, &trial) &&
        (trial.views > best.views ||
         (trial.views == best.views && trial.rms_reprojection_px < best.rms_reprojection_px) || !best.ok)) {
      best = trial;
      best_mask = 0;
      for (int i = 0; i < n; ++i)
        if (trial.inlier[i]) best_mask |= 1 << o[i].camera;
    }
    int c = 0;
    while (c < nc && idx[c] == limit[c]) idx[c++] = 0;
    if (c == nc) break;
    ++idx[c];
  }
  if (!best.ok) return false;
  result_.point = best;
  result_.camera_mask = best_mask;
  return true;
}

bool BallPipeline::IsKnownClutter(double t) {
  // A point where a slow object was, while no ball is tracked, is that object again.
  if (t - clutter_t_ > config_.clutter_memory_s || (result_.point.point - clutter_p_).norm() > config_.clutter_radius_m)
    return false;
  clutter_p_ = result_.point.point;  // it moves slowly: follow it
  clutter_t_ = t;
  ++clutter_points_;
  return true;
}

void BallPipeline::DropSlowTrack(double t) {
  // A track slower than any ball in play at its start, or hovering (slower than hover_speed) for
  // slow_track_s (a ball in play falls), is a ball-coloured object, such as a logo on a shirt:
  // dropped, and remembered as clutter.
  const bool tracked = filter_.status() == BallFilter::Status::kTracking;
  const double speed = filter_.estimate().vel.norm();
  const bool init = TrackStarted();
  if (!tracked || init || speed >= config_.hover_speed) slow_since_ = t;
  if (!tracked || !((init && speed < config_.min_flight_speed) || t - slow_since_ >= config_.slow_track_s)) return;
  clutter_p_ = filter_.estimate().pos;
  clutter_t_ = t;
  filter_.Reset(t);
  pending_n_ = 0;  // its points were not the ball's
  result_.outcome = BallFilter::Outcome::kRejected;
  result_.have_point = false;
  result_.camera_mask = 0;
  ++slow_tracks_;
}

void BallPipeline::ReleasePoints(double t, bool was_tracking) {
  using Outcome = BallFilter::Outcome;
  const Outcome o = result_.outcome;
  // A tracked ball's points are reported at once, also those its gate rejects (the ball beside
  // the model, e.g. at a bounce with unexpected spin); the points that start a track wait for it.
  const bool near_track = have_prediction_ && (result_.point.point - prediction_).norm() <= config_.gated_report_m;
  result_.point_ok =
      result_.have_point && (o == Outcome::kAccepted || (o == Outcome::kRejected && was_tracking && near_track));
  result_.released = pending_.data();
  result_.released_n = 0;
  // Only points the filter took wait: one it ignored (a repeated or older frame time) can never
  // start a track, and a reported one is out already.
  if (!result_.have_point || result_.point_ok || o == Outcome::kIgnored) return;
  if (pending_n_ == static_cast<int>(pending_.size())) {  // keep the newest
    for (int i = 1; i < pending_n_; ++i) pending_[i - 1] = pending_[i];
    --pending_n_;
  }
  pending_[pending_n_++] = {t, result_.point.point, result_.camera_mask, result_.point.rms_reprojection_px};
  if (TrackStarted()) {
    // The track starts at its initial fit's first point. The filter took every waiting point
    // from there on in order (its initial fit, and after a new flight's far points the ones it
    // then accepted); the older ones were not the ball's.
    const double t0 = filter_.track_start_time();
    int n = 0;
    for (int i = 0; i < pending_n_; ++i)
      if (pending_[i].t >= t0) pending_[n++] = pending_[i];
    result_.released_n = n;
    pending_n_ = 0;
  }
}

bool BallPipeline::TrackStarted() const {
  // A new flight's far points start the track at once when there are init_points of them.
  const BallFilter::Outcome o = result_.outcome;
  return o == BallFilter::Outcome::kInitialised ||
         (o == BallFilter::Outcome::kNewFlight && filter_.status() == BallFilter::Status::kTracking);
}

void BallPipeline::UpdateFlight(double t) {
  result_.new_flight = false;
  const BallEstimate& e = filter_.estimate();
  const auto remember = [&] {
    last_track_t_ = t;
    last_track_p_ = e.pos;
    last_track_v_ = e.vel;
  };
  if (result_.outcome == BallFilter::Outcome::kAccepted) remember();
  if (!TrackStarted()) return;
  const int direction = e.vel.x() < 0 ? -1 : 1;
  const double jump = (e.pos - (last_track_p_ + (t - last_track_t_) * last_track_v_)).norm();
  if (direction != last_direction_ || t - last_track_t_ > config_.new_flight_gap_s || jump > config_.new_flight_jump_m) {
    ++flight_id_;
    result_.new_flight = true;
  }
  last_direction_ = direction;
  remember();
}

const FrameSetResult& BallPipeline::Process(double t, const CameraCandidates* candidates) {
  result_.t = t;
  result_.frames = 0;
  for (int c = 0; c < triangulator_.n_cameras(); ++c) result_.frames += candidates[c].n >= 0;
  result_.have_point = Choose(t, candidates);
  const bool tracking = filter_.status() == BallFilter::Status::kTracking;
  if (result_.have_point && !tracking && IsKnownClutter(t)) result_.have_point = false;
  if (!result_.have_point) result_.camera_mask = 0;
  result_.outcome = result_.have_point ? filter_.Update(t, result_.point.point) : BallFilter::Outcome::kIgnored;
  DropSlowTrack(t);
  UpdateFlight(t);
  ReleasePoints(t, tracking);
  // The filter notices a lost track only at its next point; a state older than lost_timeout is none.
  result_.have_state = filter_.status() == BallFilter::Status::kTracking && t - filter_.time() <= config_.filter.lost_timeout;
  if (result_.have_state) {
    if (t > filter_.time()) filter_.Predict(t, &result_.state);
    else result_.state = filter_.estimate();
  }
  result_.flight_id = flight_id_;
  return result_;
}

}  // namespace ttbot::perception
