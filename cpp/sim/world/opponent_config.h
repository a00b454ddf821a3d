#pragma once
// Parameters of the simulated human opponent (cpp/opponent/): player profiles and rallies.
//
// A profile says where a player aims and how it swings. Targets are points (y, z) on the
// robot's virtual hitting plane: first a region of the robot (forehand y < −0.25, middle,
// backhand y > 0.25) drawn with `region_weights`, then y uniform within ±target_y_spread of
// the region's centre and z uniform within ±target_z_spread of target_z. The ball must bounce
// on the robot's half at x = bounce_x (± bounce_x_spread) on its way there.
//
// The swing (racket centre, world frame; the opponent stands at x > 1.37 and faces −x):
//   ready pose ──backswing_s──▶ backswing pose ──forward_s──▶ contact ──follow_s──▶ rest ──▶ ready
// The backswing pose is the same for every target (ready + backswing_offset) mixed by
// `early_cue` ∈ [0, 1] with a target-dependent one (the contact pose pulled back along the
// racket's velocity), so the stroke reveals the target progressively: little before the
// forward swing (more for a large early_cue), fully at contact. Human variability: contact
// timing jitter (timing_sigma), execution noise on the racket velocity and normal growing with
// the racket's speed, and with probability late_change_probability a new target drawn during
// the forward swing (the swing is replanned from where the racket is).

#include <array>
#include <stdexcept>
#include <string>
#include <vector>

#include "common/serialize.h"

namespace ttbot::sim {

struct PlayerProfile {
  std::string name = "A";
  std::array<double, 3> region_weights = {1.0, 1.0, 1.0};   ///< forehand, middle, backhand (normalised)
  std::array<double, 3> region_center_y = {-0.45, 0.0, 0.45};  ///< [m] on the robot's hitting plane
  double target_y_spread = 0.08;   ///< [m] uniform half-width around the region centre
  double target_z = 1.0;           ///< [m]
  double target_z_spread = 0.05;   ///< [m]
  double bounce_x = -0.75;         ///< where the ball bounces on the robot's half [m]
  double bounce_x_spread = 0.08;   ///< [m]
  double contact_x = 1.65;         ///< the opponent meets the ball where it crosses x = this [m]
  double backswing_s = 0.30;       ///< ready -> backswing pose [s]
  double forward_s = 0.16;         ///< backswing pose -> contact [s]
  double follow_s = 0.20;          ///< contact -> rest [s]
  std::array<double, 3> backswing_offset = {0.30, 0.0, -0.15};  ///< from the ready pose [m]
  double early_cue = 0.2;          ///< share of the target-dependent backswing pose [1]
  double timing_sigma = 0.004;     ///< contact-time jitter [s]
  double velocity_noise = 0.02;    ///< racket velocity noise per m/s of racket speed [1]
  double normal_noise_deg = 0.6;   ///< racket normal noise per m/s of racket speed [deg]
  double late_change_probability = 0.1;

  void Check() const {
    double sum = 0;
    for (double w : region_weights) sum += w;
    if (!(sum > 0)) throw std::invalid_argument("region_weights must not all be 0");
  }

  template <class A> void Serialize(A* a) {
    using common::Limits;
    a->Visit("name", &name, "profile name");
    a->Visit("region_weights", &region_weights, "probability weights of the forehand, middle, backhand regions", Limits::Range(0, 100));
    a->Visit("region_center_y", &region_center_y, "target y per region on the robot's hitting plane [m]", Limits::Range(-1, 1));
    a->Visit("target_y_spread", &target_y_spread, "uniform half-width of the target y [m]", Limits::Range(0, 0.5));
    a->Visit("target_z", &target_z, "target height on the robot's hitting plane [m]", Limits::Range(0.8, 1.5));
    a->Visit("target_z_spread", &target_z_spread, "uniform half-width of the target height [m]", Limits::Range(0, 0.3));
    a->Visit("bounce_x", &bounce_x, "bounce point on the robot's half [m]", Limits::Range(-1.3, -0.2));
    a->Visit("bounce_x_spread", &bounce_x_spread, "uniform half-width of the bounce point [m]", Limits::Range(0, 0.4));
    a->Visit("contact_x", &contact_x, "x where the opponent meets the ball [m]", Limits::Range(1.3, 2.5));
    a->Visit("backswing_s", &backswing_s, "duration of the backswing [s]", Limits::Range(0.05, 1.5));
    a->Visit("forward_s", &forward_s, "duration of the forward swing [s]", Limits::Range(0.05, 0.6));
    a->Visit("follow_s", &follow_s, "duration of the follow-through [s]", Limits::Range(0.05, 1.0));
    a->Visit("backswing_offset", &backswing_offset, "backswing pose relative to the ready pose [m]", Limits::Range(-1, 1));
    a->Visit("early_cue", &early_cue, "share of the target-dependent backswing pose", Limits::Range(0, 1));
    a->Visit("timing_sigma", &timing_sigma, "contact-time jitter [s]", Limits::Range(0, 0.05));
    a->Visit("velocity_noise", &velocity_noise, "racket velocity noise per m/s of racket speed", Limits::Range(0, 0.5));
    a->Visit("normal_noise_deg", &normal_noise_deg, "racket normal noise per m/s of racket speed [deg]", Limits::Range(0, 10));
    a->Visit("late_change_probability", &late_change_probability, "probability of a new target during the forward swing",
             Limits::Range(0, 1));
  }
};

/// Player A spreads its targets over the robot's three regions; B–E, with other styles, aim
/// mostly at the robot's middle (as the anticipation paper's other players did).
inline std::vector<PlayerProfile> DefaultPlayerProfiles() {
  std::vector<PlayerProfile> p(5);
  p[0].name = "A";
  p[1].name = "B";
  p[1].region_weights = {0.15, 0.7, 0.15};
  p[1].forward_s = 0.13;
  p[1].early_cue = 0.1;
  p[2].name = "C";
  p[2].region_weights = {0.1, 0.8, 0.1};
  p[2].backswing_offset = {0.25, 0.1, -0.05};
  p[2].forward_s = 0.2;
  p[2].early_cue = 0.35;
  p[3].name = "D";
  p[3].region_weights = {0.1, 0.75, 0.15};
  p[3].target_z = 0.97;
  p[3].target_z_spread = 0.03;
  p[3].late_change_probability = 0.2;
  p[4].name = "E";
  p[4].region_weights = {0.1, 0.8, 0.1};
  p[4].velocity_noise = 0.035;
  p[4].bounce_x = -0.85;
  return p;
}

struct OpponentConfig {
  bool enabled = false;            ///< rallies against the simulated opponent (the launcher then rests)
  std::string player = "A";        ///< name of the profile that plays
  std::vector<PlayerProfile> profiles = DefaultPlayerProfiles();
  std::array<double, 3> ready_position = {1.75, 0.0, 1.0};  ///< racket centre between strokes [m]
  double rally_pause_s = 1.0;      ///< between the end of a rally and the next start [s]
  double rally_timeout_s = 40.0;   ///< a rally longer than this is ended [s]
  /// The ball put in play for the opponent's first stroke: position and velocity [m, m/s].
  std::array<double, 3> feed_position = {0.3, 0.0, 1.0};
  std::array<double, 3> feed_velocity = {3.0, 0.0, 1.0};
  double feed_y_spread = 0.15;     ///< uniform half-width of the feed's y [m]
  /// The opponent's perception of the ball: truth plus Gaussian noise.
  double ball_position_sigma = 0.005;  ///< [m]
  double ball_velocity_sigma = 0.05;   ///< [m/s]

  /// Index of `player` in profiles; throws std::invalid_argument when absent.
  int PlayerIndex() const {
    for (std::size_t i = 0; i < profiles.size(); ++i)
      if (profiles[i].name == player) return static_cast<int>(i);
    std::string names;
    for (const auto& p : profiles) names += (names.empty() ? "" : ", ") + p.name;
    throw std::invalid_argument("player '" + player + "' is none of the profiles {" + names + "}");
  }
  void Check() const {
    if (profiles.empty()) throw std::invalid_argument("profiles must not be empty");
    PlayerIndex();
  }

  template <class A> void Serialize(A* a) {
    using common::Limits;
    a->Visit("enabled", &enabled, "rallies against the simulated opponent (the launcher rests)");
    a->Visit("player", &player, "name of the profile that plays");
    a->Visit("profiles", &profiles, "player profiles");
    a->Visit("ready_position", &ready_position, "opponent racket centre between strokes [m]", Limits::Range(-5, 5));
    a->Visit("rally_pause_s", &rally_pause_s, "pause between rallies [s]", Limits::Range(0, 10));
    a->Visit("rally_timeout_s", &rally_timeout_s, "a rally longer than this ends [s]", Limits::Range(1, 600));
    a->Visit("feed_position", &feed_position, "where the ball for the first stroke starts [m]", Limits::Range(-5, 5));
    a->Visit("feed_velocity", &feed_velocity, "its velocity [m/s]", Limits::Range(-20, 20));
    a->Visit("feed_y_spread", &feed_y_spread, "uniform half-width of the feed's y [m]", Limits::Range(0, 0.5));
    a->Visit("ball_position_sigma", &ball_position_sigma, "the opponent's ball position noise [m]", Limits::Range(0, 0.1));
    a->Visit("ball_velocity_sigma", &ball_velocity_sigma, "the opponent's ball velocity noise [m/s]", Limits::Range(0, 1));
  }
};

}  // namespace ttbot::sim
