#include "app/bench_racket3d.h"

#include <Eigen/Geometry>
#include <array>
#include <vector>

#include "perception/racket_pose_estimator.h"
#include "sim/imaging/racket_disc_mask.h"
#include "sim/world/camera_rig.h"

namespace ttbot::bench {

Result BenchRacketPose(double seconds) {
  std::vector<perception::CameraModel> cams;
  for (const auto& c : sim::CameraRig{}.opponent_cameras)
    cams.push_back(perception::CameraModel::FromConfig(c, {-0.21, 0.06, 8e-4, -5e-4, -0.01}));
  perception::RacketPoseEstimator est(cams.data(), static_cast<int>(cams.size()), {}, 1);
  // 64 frame sets of random stroke poses (centre x 1.4-2.4, |y| ≤ 0.9, z 0.6-1.6, normal within
  // 40° of −x), masks with boundary noise and false pixels, rendered before timing.
  common::Rng rng(1);
  sim::RacketDiscMaskOptions o;
  o.vertex_noise_px = 0.3;
  o.boundary_flip = 0.05;
  o.false_pixels = 4;
  struct Set {
    std::array<cv::Mat, 3> masks;
    std::array<perception::RacketView, 3> views;
  };
  std::vector<Set> sets(64);
  for (Set& s : sets) {
    const Eigen::Vector3d c(rng.Uniform(1.4, 2.4), rng.Uniform(-0.9, 0.9), rng.Uniform(0.6, 1.6));
    const double tilt = 40.0 * M_PI / 180.0 * std::sqrt(rng.Uniform01()), dir = rng.Uniform(0, 2 * M_PI);
    const Eigen::Vector3d n = Eigen::AngleAxisd(tilt, Eigen::Vector3d(0, std::cos(dir), std::sin(dir))) *
                              -Eigen::Vector3d::UnitX();
    for (int i = 0; i < 3; ++i) {
      s.views[i].camera = i;
      s.views[i].valid = sim::RenderRacketDiscMask(cams[i], c, n, o, &rng, &s.masks[i], &s.views[i].window);
      s.views[i].mask = &s.masks[i];
    }
  }
  std::size_t k = 0;
  int64_t ok = 0, calls = 0;
  perception::RacketPoseEstimate e;
  Result res = Measure("racket_pose", seconds, [&] {
    const Set& s = sets[k % sets.size()];
    ok += est.Estimate(static_cast<double>(k) / 60.0, s.views.data(), 3, &e);
    ++k, ++calls;
  });
  res.note = "one 3-camera racket frame set (synthetic masks); " + Num(static_cast<double>(ok) / calls) +
             " gave a pose";
  return res;
}

}  // namespace ttbot::bench
