#include "sim/imaging/served_flights.h"

#include <cmath>

namespace ttbot::sim {

sim::RacketState SwayingRacket(double t) {
  sim::RacketState r;
  r.center = Eigen::Vector3d(2.0 + 0.1 * std::sin(1.3 * t), -0.35 + 0.25 * std::sin(0.9 * t), 1.0 + 0.1 * std::cos(1.7 * t));
  r.orientation = Eigen::Quaterniond(Eigen::AngleAxisd(0.5 * M_PI + 0.3 * std::sin(t), Eigen::Vector3d::UnitY()));
  r.normal = r.orientation * Eigen::Vector3d::UnitZ();
  return r;
}

std::vector<ServedFrame> ServedFlights(int n_serves, uint64_t seed, double frame_dt) {
  sim::BallLauncher launcher(sim::LauncherConfig{}, seed);
  sim::BallSimulator sim(models::TableConfig{}, models::RacketGeometry{});
  std::vector<ServedFrame> frames;
  double t = 0;
  sim::ContactEvent events[4];
  for (int s = 0; s < n_serves; ++s) {
    const sim::Serve serve = launcher.NextServe();
    sim.SetCoefficients(serve.coefficients);
    sim.Reset(serve.state);
    for (int k = 0; k < 400; ++k) {
      const models::BallState& b = sim.state();
      if (b.pos.x() < -2.6 || b.pos.z() < 0.15) break;
      ServedFrame f;
      f.t = t;
      f.pos = b.pos, f.vel = b.vel;
      f.racket = SwayingRacket(t);
      f.figure = sim::PoseOpponentFigure(f.racket, models::RacketGeometry{});
      frames.push_back(f);
      for (int i = 0; i < 5; ++i) sim.Step(frame_dt / 5, nullptr, 0, events, 4);
      t += frame_dt;
    }
  }
  return frames;
}

}  // namespace ttbot::sim
