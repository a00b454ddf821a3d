#pragma once
// The whole configuration of ttbot-rt: one struct, loaded from YAML at the program's edge
// (cpp/common/yaml_archive.h) and merged over these defaults.

#include "common/serialize.h"
#include "control/inverse_dynamics_controller.h"
#include "planning/strike_planner.h"
#include "robot/robot_safety_config.h"
#include "rt/executive_config.h"
#include "rt/perception_config.h"
#include "sim/imaging/camera_faults.h"
#include "sim/world/stroke_judge.h"
#include "sim/world/world_config.h"
#include "wire/security_config.h"

namespace ttbot::rt {

/// Simulated sensing without perception (perception.ball_source "truth_plus_noise"): truth plus Gaussian noise.
struct SensingConfig {
  double ball_position_sigma = 0.005;    ///< [m]
  double ball_velocity_sigma = 0.05;     ///< [m/s]
  double racket_position_sigma = 0.005;  ///< [m]
  double racket_normal_sigma = 0.02;     ///< [rad]
  double racket_velocity_sigma = 0.05;   ///< [m/s]

  template <class A> void Serialize(A* a) {
    using common::Limits;
    a->Visit("ball_position_sigma", &ball_position_sigma, "ball position noise of TT_BALL_STATE [m]", Limits::Range(0, 1));
    a->Visit("ball_velocity_sigma", &ball_velocity_sigma, "ball velocity noise of TT_BALL_STATE [m/s]", Limits::Range(0, 10));
    a->Visit("racket_position_sigma", &racket_position_sigma, "opponent racket position noise [m]", Limits::Range(0, 1));
    a->Visit("racket_normal_sigma", &racket_normal_sigma, "opponent racket normal noise [rad]", Limits::Range(0, 1));
    a->Visit("racket_velocity_sigma", &racket_velocity_sigma, "opponent racket velocity noise [m/s]", Limits::Range(0, 10));
  }
};

struct SystemConfig {
  ExecutiveConfig executive;
  LcmConfig lcm;
  sim::WorldConfig world;
  control::ControllerConfig controller;
  SensingConfig sensing;
  PerceptionConfig perception;
  sim::CameraFaultsConfig faults;
  planning::StrikeConfig strike;
  prediction::StrikingRewardConfig reward;
  robot::RobotSafetyConfig safety;
  wire::SecurityConfig security;

  template <class A> void Serialize(A* a) {
    a->Visit("executive", &executive, "realtime executive: clock, task rates, scheduling");
    a->Visit("lcm", &lcm, "the wire");
    a->Visit("world", &world, "the simulated world");
    a->Visit("controller", &controller, "inverse-dynamics joint controller");
    a->Visit("sensing", &sensing, "truth-plus-noise sensing (when perception is switched off)");
    a->Visit("perception", &perception, "cameras, ball detection, triangulation, Kalman filter");
    a->Visit("faults", &faults, "faults of the world's cameras: dead, frozen, bursts of dropped frames, false blobs, miscalibration");
    a->Visit("strike", &strike, "the striking pipeline: prediction, decision, hitting state, IK, plans");
    a->Visit("reward", &reward, "the striking-point paper's stroke reward (eqs. 10-15), on the robot's own data and on the truth");
    a->Visit("safety", &safety, "the safety supervisor: limits watched every control tick, the arm stopped and held on a violation until RESET");
    a->Visit("security", &security, "who may command the robot: the HMAC-SHA256 key and which inbound messages must be signed with it");
  }
};

}  // namespace ttbot::rt
