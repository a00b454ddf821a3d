#pragma once
// Everything that defines the simulated world.

#include <array>

#include "common/serialize.h"
#include "models/ball_model.h"
#include "models/racket_geometry.h"
#include "models/table.h"
#include "models/wam_config.h"
#include "sim/shared_models.h"
#include "sim/world/ball_model_config.h"
#include "sim/world/camera_rig.h"
#include "sim/world/launcher.h"
#include "sim/world/opponent_config.h"

namespace ttbot::sim {

/// Where the opponent's racket waits while no opponent model moves it (opponent issue).
struct OpponentRacketConfig {
  // Put aside, beyond the end line and outside the side line: in launcher runs the robot's
  // returns must not bounce off it back at the robot.
  std::array<double, 3> idle_position = {2.6, 1.1, 0.8};  ///< [m]
  std::array<double, 3> idle_normal = {-1.0, 0.0, 0.0};     ///< faces the robot

  template <class A> void Serialize(A* a) {
    using common::Limits;
    a->Visit("idle_position", &idle_position, "racket centre while idle [m]", Limits::Range(-5, 5));
    a->Visit("idle_normal", &idle_normal, "racket normal while idle (normalised on load)", Limits::Range(-1, 1));
  }
};

/// A push on the arm (someone bumps it): an external torque on one joint for a while, applied in
/// the physics (MuJoCo's qfrc_applied). The safety tests' physical fault; off by default.
struct ArmPushConfig {
  double at_s = -1.0;       ///< start (sim time); < 0: never [s]
  double duration_s = 0.03; ///< [s]
  int joint = 4;            ///< 0-based joint index
  double torque = 40.0;     ///< [N m]

  template <class A> void Serialize(A* a) {
    using common::Limits;
    a->Visit("at_s", &at_s, "sim time of a push on the arm, < 0: none [s]", Limits::Range(-1, 1e9));
    a->Visit("duration_s", &duration_s, "how long the push lasts [s]", Limits::Range(0, 10));
    a->Visit("joint", &joint, "the pushed joint (0-based)", Limits::Range(0, 6));
    a->Visit("torque", &torque, "external torque on that joint [N m]", Limits::Range(-1000, 1000));
  }
};

struct WorldConfig {
  TableConfig table;
  RacketGeometry racket;
  BallModelConfig ball;
  LauncherConfig launcher;
  WamConfig wam;
  CameraRig cameras;
  OpponentRacketConfig opponent_racket;
  OpponentConfig opponent;
  ArmPushConfig arm_push;

  template <class A> void Serialize(A* a) {
    a->Visit("table", &table, "ITTF table and net");
    a->Visit("racket", &racket, "racket blade shape (both rackets)");
    a->Visit("ball", &ball, "ball coefficients: nominal values and per-serve spread");
    a->Visit("launcher", &launcher, "ball launcher distributions");
    a->Visit("wam", &wam, "the Barrett WAM: mount, limits, inertias, racket mount, awaiting pose");
    a->Visit("cameras", &cameras, "camera placement");
    a->Visit("opponent_racket", &opponent_racket, "the opponent's racket");
    a->Visit("opponent", &opponent, "the simulated human opponent and rallies");
    a->Visit("arm_push", &arm_push, "a push on the arm (an external joint torque) at a given time: a fault for the safety tests");
  }
};

}  // namespace ttbot::sim
