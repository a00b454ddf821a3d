#include "app/bench_racket.h"

#include <vector>

#include "imaging/racket_stroke_recorder.h"
#include "perception/racket_crf_tracker.h"

namespace ttbot::bench {

namespace {

// Racket states and figures of two recorded strokes, seen by opponent camera 0.
struct StrokeScenes {
  std::vector<world::RacketState> rackets;
  std::vector<cv::Mat> frames;
};

StrokeScenes RecordScenes() {
  StrokeScenes s;
  imaging::RacketRecordingOptions o;
  o.strokes = 2;
  o.seed = 3;
  o.image.drop_probability = 0;
  imaging::RecordRacketStrokes(o, [&](const imaging::RecordedFrame& f) {
    if (f.camera != 0) return;
    s.rackets.push_back(f.racket);
    s.frames.push_back(f.image->clone());
  });
  return s;
}

}  // namespace

Result BenchRenderOpponentCamera(double seconds) {
  const StrokeScenes scenes = RecordScenes();
  const world::WorldConfig wc;
  imaging::OpponentImageConfig ic;
  ic.drop_probability = 0;
  imaging::OpponentCameraRenderer r(perception::CameraModel::FromConfig(wc.cameras.opponent_cameras[0]), wc.table,
                                    wc.racket, ic, 1);
  std::size_t k = 0;
  const cv::Mat* img = nullptr;
  const Eigen::Vector3d ball(1.2, 0.1, 1.0);
  Result res = Measure("render_opponent_camera", seconds, [&] {
    const world::RacketState& rs = scenes.rackets[k++ % scenes.rackets.size()];
    r.Render(0.0, rs, imaging::PoseOpponentFigure(rs, wc.racket), &ball, &img);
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

}  // namespace ttbot::bench
