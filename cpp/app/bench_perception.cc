#include "app/bench_perception.h"

#include <random>
#include <vector>

#include <memory>

#include "perception/ball_detector.h"
#include "perception/ball_filter.h"
#include "perception/ball_pipeline.h"
#include "perception/triangulation.h"
#include "sim/imaging/ball_camera_renderer.h"
#include "sim/imaging/served_flights.h"
#include "sim/world/ball_simulator.h"
#include "sim/world/camera_rig.h"
#include "sim/world/launcher.h"

namespace ttbot::bench {

Result BenchTriangulation(double seconds) {
  std::vector<perception::CameraModel> cams;
  for (const auto& c : sim::CameraRig{}.ball_cameras)
    cams.push_back(perception::CameraModel::FromConfig(c, {-0.21, 0.06, 8e-4, -5e-4, -0.01}));
  const perception::Triangulator tri(cams.data(), static_cast<int>(cams.size()));
  // 256 frame sets of points over the table, 0.3 px noise, every 10th with one wrong view.
  std::mt19937 rng(1);
  std::uniform_real_distribution<double> x(-1.6, 1.6), y(-0.8, 0.8), z(0.8, 1.5);
  std::normal_distribution<double> noise(0.0, 0.3);
  struct Set {
    perception::Observation obs[8];
    int n = 0;
  };
  std::vector<Set> sets;
  while (sets.size() < 256) {
    const Eigen::Vector3d X(x(rng), y(rng), z(rng));
    Set s;
    for (int i = 0; i < static_cast<int>(cams.size()); ++i) {
      Eigen::Vector2d p;
      if (!cams[i].Project(X, &p) || !cams[i].InImage(p, 2.0)) continue;
      s.obs[s.n].camera = i;
      s.obs[s.n].pixel = p + Eigen::Vector2d(noise(rng), noise(rng));
      ++s.n;
    }
    if (s.n < 2) continue;
    if (sets.size() % 10 == 0) s.obs[0].pixel += Eigen::Vector2d(25, -18);
    sets.push_back(s);
  }
  std::size_t k = 0;
  int64_t ok = 0, calls = 0;
  perception::TriangulationResult r;
  Result res = Measure("triangulation", seconds, [&] {
    const Set& s = sets[k++ % sets.size()];
    ok += tri.Solve(s.obs, s.n, &r);
    ++calls;
  });
  res.note = "one ball frame set, 2-4 views, 1 in 10 with a wrong view; " +
             Num(static_cast<double>(ok) / calls) + " gave a point";
  return res;
}

namespace {

// The four ball cameras of the rig, each with its renderer and detector, and served flights
// (8 serves, ~1700 frame sets) played through them in a loop.
struct BallRig {
  std::vector<perception::CameraModel> cams;
  std::vector<std::unique_ptr<sim::BallCameraRenderer>> renderers;
  std::vector<std::unique_ptr<perception::BallDetector>> detectors;
  std::vector<sim::ServedFrame> frames;
  std::size_t next = 0;
  const cv::Mat* images[4] = {};
  int rendered = 0;

  BallRig() : frames(sim::ServedFlights(8, 11)) {
    int i = 0;
    for (const auto& c : sim::CameraRig{}.ball_cameras) {
      cams.push_back(perception::CameraModel::FromConfig(c));
      renderers.push_back(std::make_unique<sim::BallCameraRenderer>(cams.back(), models::TableConfig{}, 0.02,
                                                                        sim::BallImageConfig{}, 100 + i++));
      detectors.push_back(std::make_unique<perception::BallDetector>(perception::BallDetectorConfig{}, c.width, c.height));
    }
  }
  const sim::ServedFrame& Frame() const { return frames[next % frames.size()]; }
  bool RenderCamera(int c) {
    const sim::ServedFrame& f = Frame();
    return renderers[c]->Render(f.t + Lap(), f.pos, f.vel, true, &f.figure, &f.racket, &images[c]);
  }
  void RenderAll() {
    for (int c = 0; c < 4; ++c) RenderCamera(c);
    ++next;
  }
  // Time keeps increasing over laps of the flights (the renderer's gain drift reads it).
  double Lap() const { return static_cast<double>(next / frames.size()) * (frames.back().t + 0.005); }
};

}  // namespace

Result BenchRenderBallCamera(double seconds) {
  BallRig rig;
  int c = 0;
  int64_t calls = 0;
  Result res = Measure("render_ball_camera", seconds, [&] {
    rig.RenderCamera(c);
    if (++c == 4) c = 0, ++rig.next;
    ++calls;
  });
  int64_t redraws = 0;
  for (const auto& r : rig.renderers) redraws += r->figure_redraws();
  res.note = "one 640x480 ball-camera frame of served flights with the opponent (4 cameras in turn); the figure "
             "redrawn in " + Num(static_cast<double>(redraws) / calls) + " of the frames";
  return res;
}

Result BenchDetectBallRoi(double seconds) {
  BallRig rig;
  int c = 3, n = 0;
  perception::BallDetection det[8];
  int64_t calls = 0, full = 0;
  Result res = Measure(
      "detect_ball_roi", seconds,
      [&] {
        n = rig.detectors[c]->Detect(*rig.images[c], det, 8);
        full += rig.detectors[c]->searched_full_frame(), ++calls;
      },
      [&] {  // untimed: the next camera's frame, hinted with the true projected centre
        if (++c == 4) c = 0, ++rig.next;
        rig.RenderCamera(c);
        rig.detectors[c]->Hint(rig.renderers[c]->last_ball().centre_px, rig.renderers[c]->last_ball().radius_px);
      });
  res.note = "BallDetector::Detect in ROI mode (hinted); " + Num(static_cast<double>(full) / calls) +
             " of the frames fell back to a full search";
  return res;
}

Result BenchDetectBallAcquire(double seconds) {
  BallRig rig;
  int c = 3;
  perception::BallDetection det[8];
  Result res = Measure(
      "detect_ball_acquire", seconds, [&] { rig.detectors[c]->Detect(*rig.images[c], det, 8); },
      [&] {  // untimed: the next camera's frame, and the track forgotten
        if (++c == 4) c = 0, ++rig.next;
        rig.RenderCamera(c);
        rig.detectors[c]->Reset();
      });
  res.note = "BallDetector::Detect, full-frame search every frame (track reset)";
  return res;
}

Result BenchDetectBall(double seconds) {
  BallRig rig;
  int c = 3;
  perception::BallDetection det[8];
  int64_t calls = 0, full = 0;
  Result res = Measure(
      "detect_ball", seconds,
      [&] {
        rig.detectors[c]->Detect(*rig.images[c], det, 8);
        full += rig.detectors[c]->searched_full_frame(), ++calls;
      },
      [&] {
        if (++c == 4) c = 0, ++rig.next;
        rig.RenderCamera(c);
      });
  res.note = "BallDetector::Detect as in served flights, no hints; " + Num(static_cast<double>(full) / calls) +
             " full searches";
  return res;
}

Result BenchBallFrameset(double seconds) {
  BallRig rig;
  // The robot's path: perception::BallPipeline (association, triangulation, filter), whose
  // prediction hints every detector's ROI.
  perception::BallPipeline pipeline(rig.cams.data(), 4, perception::BallPipelineConfig{});
  perception::BallDetection det[4][4];
  perception::CameraCandidates cand[4];
  int64_t sets = 0, points = 0, hints = 0;
  Result res = Measure(
      "ball_frameset", seconds,
      [&] {
        const double t = rig.Frame().t + rig.Lap();
        for (int c = 0; c < 4; ++c) {
          cand[c] = {det[c], -1};
          if (!rig.images[c]) continue;
          Eigen::Vector2d hint;
          if (pipeline.PredictPixel(c, t, &hint)) rig.detectors[c]->Hint(hint, 3.0), ++hints;
          cand[c].n = rig.detectors[c]->Detect(*rig.images[c], det[c], 4);
        }
        points += pipeline.Process(t, cand).have_point;
        ++sets;
      },
      [&] {
        ++rig.next;
        for (int c = 0; c < 4; ++c) rig.RenderCamera(c);
      });
  res.note = "4 x (BallPipeline::PredictPixel hint + BallDetector::Detect) + BallPipeline::Process (association, "
             "Triangulator::Solve, BallFilter::Update), frames pre-rendered; " +
             Num(static_cast<double>(points) / sets) + " of the sets gave a 3D point, " +
             Num(static_cast<double>(hints) / (4.0 * sets)) + " of the detections hinted";
  return res;
}

Result BenchBallFilter(const std::string& name, double seconds, bool spin) {
  // 32 launcher serves (per-serve coefficients and spin), truth at 1 ms, 2 mm points at 200 Hz
  // from the serve until 0.8 s (through the bounce); one call = one Update on the next point.
  struct Point {
    double t;
    Eigen::Vector3d z;
  };
  std::vector<Point> pts;
  sim::BallLauncher launcher(sim::LauncherConfig{}, 3);
  std::mt19937 rng(2);
  std::normal_distribution<double> noise(0.0, 0.002);
  double t0 = 0;
  for (int i = 0; i < 32; ++i) {
    const sim::Serve sv = launcher.NextServe();
    sim::BallSimulator sim(models::TableConfig{}, models::RacketGeometry{});
    sim.SetCoefficients(sv.coefficients);
    sim.Reset(sv.state);
    for (int k = 0; k <= 160; ++k) {
      if (k > 0)
        for (int j = 0; j < 5; ++j) sim.Step(0.001, nullptr, 0, nullptr, 0);
      pts.push_back({t0 + 0.005 * k, sim.state().pos + Eigen::Vector3d(noise(rng), noise(rng), noise(rng))});
    }
    t0 += 1.0;  // > lost_timeout: every serve starts a new track
  }
  perception::BallFilterConfig cfg;
  cfg.estimate_spin = spin;
  perception::BallFilter filter(cfg);
  std::size_t k = 0;
  double offset = 0;
  int64_t tracking = 0, calls = 0;
  Result res = Measure(name, seconds, [&] {
    if (k == pts.size()) {
      k = 0;
      offset += t0;
    }
    const perception::BallFilter::Outcome o = filter.Update(pts[k].t + offset, pts[k].z);
    tracking += o == perception::BallFilter::Outcome::kAccepted || o == perception::BallFilter::Outcome::kRejected;
    ++k;
    ++calls;
  });
  res.note = std::string(spin ? "9-state (p, v, w)" : "6-state (p, v)") + " EKF, launcher serves through the bounce; " +
             Num(static_cast<double>(tracking) / calls) + " of the calls tracking (rest: init points)";
  return res;
}

}  // namespace ttbot::bench
