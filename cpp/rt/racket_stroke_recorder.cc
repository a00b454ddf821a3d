#include "rt/racket_stroke_recorder.h"

#include <algorithm>
#include <cmath>
#include <memory>
#include <vector>

#include "rt/system_config.h"
#include "sim/opponent/rally_referee.h"
#include "sim/world/world.h"

namespace ttbot::rt {

int RecordRacketStrokes(const RacketRecordingOptions& o, const std::function<void(const RecordedFrame&)>& on_frame,
                        const std::function<void(int)>& on_stroke_end) {
  rt::SystemConfig config;
  config.world.opponent.enabled = true;
  config.world.opponent.player = o.player;
  const double dt = 1.0 / config.executive.physics_hz;
  sim::World w(config.world, dt, o.seed);
  w.set_serving(false);
  sim::RallyReferee referee(config.world, config.strike.prediction, config.strike.hitting, o.seed);

  const auto& cams = config.world.cameras.opponent_cameras;
  std::vector<std::unique_ptr<sim::OpponentCameraRenderer>> renderers;
  std::vector<double> next_frame_t;
  for (std::size_t i = 0; i < cams.size(); ++i) {
    renderers.push_back(std::make_unique<sim::OpponentCameraRenderer>(perception::CameraModel::FromConfig(cams[i]),
                                                                 config.world.table, config.world.racket, o.image,
                                                                 o.seed * 7919 + i));
    next_frame_t.push_back(0.0);
  }
  int stroke = 0;
  bool in_stroke = false;
  while (stroke < o.strokes && w.time() < o.max_sim_s) {
    referee.BeforeStep(&w);
    w.Step();
    referee.AfterStep(w, 0);
    const bool stroking = referee.opponent().phase() != sim::Opponent::Phase::kReady &&
                          referee.opponent().phase() != sim::Opponent::Phase::kReturn;
    if (in_stroke && !stroking) {
      if (on_stroke_end) on_stroke_end(stroke);
      ++stroke;
    }
    in_stroke = stroking;
    for (std::size_t i = 0; i < cams.size(); ++i) {
      if (w.time() + 1e-9 < next_frame_t[i]) continue;
      next_frame_t[i] += 1.0 / cams[i].fps;
      if (!stroking) continue;
      RecordedFrame f;
      f.stroke = stroke;
      f.camera = static_cast<int>(i);
      f.t = w.time();
      f.racket = w.opponent_racket();
      f.renderer = renderers[i].get();
      f.racket_in_front = renderers[i]->camera().Project(f.racket.center, &f.racket_px);
      const sim::OpponentFigure figure = sim::PoseOpponentFigure(f.racket, config.world.racket);
      const Eigen::Vector3d ball = w.ball().state.pos;
      if (!renderers[i]->Render(f.t, f.racket, figure, w.ball().in_play ? &ball : nullptr, &f.image)) continue;
      on_frame(f);
    }
  }
  return stroke;
}

}  // namespace ttbot::rt

namespace ttbot::rt {

namespace {

constexpr int kContextPx = 96;

// Full-frame frames of one camera's current run of labels, cropped when the run ends.
struct PendingSequence {
  std::vector<cv::Mat> colour;
  std::vector<Eigen::Vector2i> label;  // full-image grid
};

void Flush(int camera, int window_px, int step, int D_px, int width, int height, PendingSequence* p,
           perception::RacketCrfTrainingSet* set) {
  if (p->label.size() >= 2) {
    Eigen::Vector2i lo = p->label[0], hi = p->label[0];
    for (const auto& l : p->label) lo = lo.cwiseMin(l), hi = hi.cwiseMax(l);
    // Generous context around the labels, so that the likelihood's normaliser Z sees the
    // distractors near the opponent that the tracker will meet on the full image.
    const int margin = (window_px + D_px + kContextPx) / step;  // in cells
    const int cx0 = std::max(0, lo.x() - margin), cy0 = std::max(0, lo.y() - margin);
    const int cx1 = std::min(width / step, hi.x() + window_px / step + margin);
    const int cy1 = std::min(height / step, hi.y() + window_px / step + margin);
    perception::RacketCrfSequence s;
    s.camera = camera;
    s.roi = cv::Rect(cx0 * step, cy0 * step, (cx1 - cx0) * step, (cy1 - cy0) * step);
    for (std::size_t t = 0; t < p->label.size(); ++t) {
      s.colour.push_back(p->colour[t](s.roi).clone());
      s.label.push_back(p->label[t] - Eigen::Vector2i(cx0, cy0));
    }
    set->Add(std::move(s));
  }
  p->colour.clear();
  p->label.clear();
}

}  // namespace

perception::RacketCrfTrainingSet RecordRacketTrainingSet(const RacketRecordingOptions& options, int window_px,
                                                         int step_px, int max_displacement_px, int* cuts) {
  perception::RacketCrfTrainingSet set(window_px, step_px, max_displacement_px);
  const int D = max_displacement_px / step_px;
  const auto cams = sim::CameraRig{}.opponent_cameras;
  std::vector<PendingSequence> pending(cams.size());
  int n_cuts = 0;
  cv::Mat face;
  auto on_frame = [&](const RecordedFrame& f) {
    const auto& cam = cams[f.camera];
    const perception::CrfGrid g = perception::CrfGrid::For(cam.width, cam.height, step_px, window_px / step_px);
    const double half = 0.5 * (window_px - 1);
    const Eigen::Vector2i l(static_cast<int>(std::lround((f.racket_px.x() - half) / step_px)),
                            static_cast<int>(std::lround((f.racket_px.y() - half) / step_px)));
    PendingSequence& p = pending[f.camera];
    const bool on_grid = f.racket_in_front && l.x() >= 0 && l.y() >= 0 && l.x() < g.nx && l.y() < g.ny;
    const bool jump = !p.label.empty() && on_grid && (l - p.label.back()).cwiseAbs().maxCoeff() > D;
    if (!on_grid || jump) {
      ++n_cuts;
      Flush(f.camera, window_px, step_px, max_displacement_px, cam.width, cam.height, &p, &set);
      if (!on_grid) return;
    }
    f.renderer->VisibleFaceMask(&face);
    cv::Mat colour(f.image->rows, f.image->cols, CV_16U);
    for (int y = 0; y < colour.rows; ++y) {
      const uint8_t* px = f.image->ptr<uint8_t>(y);
      const uint8_t* m = face.ptr<uint8_t>(y);
      uint16_t* c = colour.ptr<uint16_t>(y);
      for (int x = 0; x < colour.cols; ++x, px += 3)
        c[x] = static_cast<uint16_t>(perception::ColorPalette::ColourIndex(px[0], px[1], px[2]) |
                                     (m[x] ? perception::RacketCrfSequence::kFaceBit : 0));
    }
    p.colour.push_back(colour);
    p.label.push_back(l);
  };
  auto on_stroke_end = [&](int) {
    for (std::size_t i = 0; i < cams.size(); ++i)
      Flush(static_cast<int>(i), window_px, step_px, max_displacement_px, cams[i].width, cams[i].height, &pending[i],
            &set);
  };
  RecordRacketStrokes(options, on_frame, on_stroke_end);
  for (std::size_t i = 0; i < cams.size(); ++i)
    Flush(static_cast<int>(i), window_px, step_px, max_displacement_px, cams[i].width, cams[i].height, &pending[i], &set);
  if (cuts) *cuts = n_cuts;
  return set;
}

}  // namespace ttbot::rt
