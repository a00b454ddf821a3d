#include "app/bench_racket.h"

#include <vector>

#include <array>
#include <map>
#include <memory>

#include "perception/racket_crf_tracker.h"
#include "perception/racket_pose_estimator.h"
#include "rt/racket_perception_config.h"
#include "rt/racket_stroke_recorder.h"

namespace ttbot::bench {

namespace {

// Racket states and figures of two recorded strokes, seen by opponent camera 0.
struct StrokeScenes {
  std::vector<sim::RacketState> rackets;
  std::vector<cv::Mat> frames;
};

StrokeScenes RecordScenes() {
  StrokeScenes s;
  rt::RacketRecordingOptions o;
  o.strokes = 2;
  o.seed = 3;
  o.image.drop_probability = 0;
  rt::RecordRacketStrokes(o, [&](const rt::RecordedFrame& f) {
    if (f.camera != 0) return;
    s.rackets.push_back(f.racket);
    s.frames.push_back(f.image->clone());
  });
  return s;
}

}  // namespace

Result BenchRenderOpponentCamera(double seconds) {
  const StrokeScenes scenes = RecordScenes();
  const sim::WorldConfig wc;
  sim::OpponentImageConfig ic;
  ic.drop_probability = 0;
  sim::OpponentCameraRenderer r(perception::CameraModel::FromConfig(wc.cameras.opponent_cameras[0]), wc.table,
                                    wc.racket, ic, 1);
  std::size_t k = 0;
  const cv::Mat* img = nullptr;
  const Eigen::Vector3d ball(1.2, 0.1, 1.0);
  Result res = Measure("render_opponent_camera", seconds, [&] {
    const sim::RacketState& rs = scenes.rackets[k++ % scenes.rackets.size()];
    r.Render(0.0, rs, sim::PoseOpponentFigure(rs, wc.racket), &ball, &img);
    DoNotOptimize(img);
  });
  res.note = "640x480, figure + racket + ball over the cached hall, " + std::to_string(scenes.rackets.size()) +
             " stroke poses";
  return res;
}

Result BenchRacketCrfUpdate(double seconds) {
  const StrokeScenes scenes = RecordScenes();
  perception::RacketCrfTracker tracker(
      perception::LoadRacketTrackerModel(perception::DefaultRacketTrackerModelPath()), 640, 480);
  std::size_t k = 0;
  cv::Mat mask;
  int pixels = 0;
  Result res = Measure("racket_crf_update", seconds, [&] {
    tracker.Update(scenes.frames[k++ % scenes.frames.size()]);
    pixels += tracker.RacketMask(&mask);
  });
  res.note = "one camera: forward step over " + std::to_string(tracker.grid().size()) +
             " configurations + racket mask";
  return res;
}

Result BenchRacketFrameset(double seconds) {
  // Frame sets of the 3 opponent cameras over recorded strokes; one call = what the racket thread
  // does for a frame set after the cameras delivered: 3 × (CRF update + racket pixels around the
  // window) + RacketPoseEstimator::Estimate.
  rt::RacketRecordingOptions o;
  o.strokes = 2;
  o.seed = 5;
  o.image.drop_probability = 0;
  std::map<double, std::array<cv::Mat, 3>> sets;
  rt::RecordRacketStrokes(o, [&](const rt::RecordedFrame& f) {
    if (f.camera < 3) sets[f.t][f.camera] = f.image->clone();
  });
  std::vector<std::array<cv::Mat, 3>> frames;
  for (auto& [t, s] : sets)
    if (!s[0].empty() && !s[1].empty() && !s[2].empty()) frames.push_back(s);
  const sim::WorldConfig wc;
  const rt::RacketPerceptionConfig rc;
  std::vector<perception::CameraModel> cams;
  for (const auto& c : wc.cameras.opponent_cameras) cams.push_back(perception::CameraModel::FromConfig(c));
  const auto model = perception::LoadRacketTrackerModel(perception::DefaultRacketTrackerModelPath());
  std::vector<std::unique_ptr<perception::RacketCrfTracker>> trackers;
  for (int c = 0; c < 3; ++c) trackers.push_back(std::make_unique<perception::RacketCrfTracker>(model, 640, 480));
  perception::RacketPoseConfig pc = rc.pose;
  perception::RacketPoseEstimator estimator(cams.data(), 3, pc, 9);
  std::array<cv::Mat, 3> masks;
  std::array<perception::RacketView, 3> views;
  perception::RacketPoseEstimate est;
  std::size_t k = 0;
  int64_t calls = 0, ok = 0;
  Result res = Measure("racket_frameset", seconds, [&] {
    const auto& f = frames[k++ % frames.size()];
    for (int c = 0; c < 3; ++c) {
      trackers[c]->Update(f[c]);
      const int n = trackers[c]->RacketMaskAround(f[c], rc.mask_margin_px, &masks[c], &views[c].window);
      views[c].camera = c;
      views[c].mask = &masks[c];
      views[c].valid = n > 0 && trackers[c]->confidence() >= rc.min_confidence;
    }
    ok += estimator.Estimate(0.0, views.data(), 3, &est);
    ++calls;
  });
  res.note = "3 x (CRF update + racket pixels) + 3-D pose, " + std::to_string(frames.size()) + " recorded frame sets; " +
             std::to_string(calls ? 100 * ok / calls : 0) + " % gave a pose";
  return res;
}

}  // namespace ttbot::bench
