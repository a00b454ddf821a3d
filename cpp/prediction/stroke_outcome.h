#pragma once
// How one of the robot's strokes ended, as the outcome hook hands it to the preparation policy
// and the striking-point selector (online learners: LSTD-Q, the striking-point database). Today
// the simulator's judge supplies it (rt/system.h); on hardware the robot's own judge will.

#include <Eigen/Core>

namespace ttbot::prediction {

struct StrokeOutcomeReport {
  int flight_id = 0;       ///< the robot's flight id of the incoming ball (0: the robot never perceived it)
  bool hit = false;        ///< the racket touched the ball
  bool over_net = false;
  bool returned = false;   ///< landed on the opponent's half
  double reward = 0.0;     ///< R = α R_p + β R_v (striking-point paper eq. 15)
  double reward_pos = 0.0;
  double reward_vel = 0.0;
  Eigen::Vector2d landing = Eigen::Vector2d::Zero();  ///< (x, y) on the table [m], when it landed
};

}  // namespace ttbot::prediction
