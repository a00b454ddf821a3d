#include "app/bench_perception.h"

#include <random>
#include <vector>

#include "perception/triangulation.h"
#include "world/camera_rig.h"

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

}  // namespace ttbot::bench
