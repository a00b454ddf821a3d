#include "app/bench_perception.h"

#include <random>
#include <vector>

#include "perception/ball_filter.h"
#include "perception/triangulation.h"
#include "world/ball_simulator.h"
#include "world/camera_rig.h"
#include "world/launcher.h"

namespace ttbot::bench {

Result BenchTriangulation(double seconds) {
  std::vector<perception::CameraModel> cams;
  for (const auto& c : world::CameraRig{}.ball_cameras)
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

Result BenchBallFilter(const std::string& name, double seconds, bool spin) {
  // 32 launcher serves (per-serve coefficients and spin), truth at 1 ms, 2 mm points at 200 Hz
  // from the serve until 0.8 s (through the bounce); one call = one Update on the next point.
  struct Point {
    double t;
    Eigen::Vector3d z;
  };
  std::vector<Point> pts;
  world::BallLauncher launcher(world::LauncherConfig{}, 3);
  std::mt19937 rng(2);
  std::normal_distribution<double> noise(0.0, 0.002);
  double t0 = 0;
  for (int i = 0; i < 32; ++i) {
    const world::Serve sv = launcher.NextServe();
    world::BallSimulator sim(world::TableConfig{}, world::RacketGeometry{});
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
