#pragma once
// Scripted scenes for the simulated ball cameras (tests and ttbot-bench): launcher serves
// simulated by sim::BallSimulator (drag, Magnus, table bounce), sampled at the ball cameras'
// 200 fps, with an opponent whose racket sways in front of its body so that the figure and its
// ball-coloured wristband and logo move. (The robot's loop renders from sim::World instead.)

#include <vector>

#include "sim/imaging/opponent_figure.h"
#include "sim/world/ball_simulator.h"
#include "sim/world/launcher.h"
#include "sim/world/world.h"

namespace ttbot::sim {

struct ServedFrame {
  double t = 0;
  Eigen::Vector3d pos = Eigen::Vector3d::Zero(), vel = Eigen::Vector3d::Zero();
  sim::RacketState racket;
  sim::OpponentFigure figure;
};

/// The opponent's racket at t: a slow sway in front of the body (no stroke).
sim::RacketState SwayingRacket(double t);

/// `n_serves` serves, each followed until it leaves the robot's end or drops near the floor,
/// one frame every `frame_dt`; the next serve starts in the frame after the last one (the ball
/// jumps back to the launcher, as after a lost ball). Deterministic in `seed`.
std::vector<ServedFrame> ServedFlights(int n_serves, uint64_t seed, double frame_dt = 0.005);

}  // namespace ttbot::sim
