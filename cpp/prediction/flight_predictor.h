#pragma once
// Flight prediction with the nominal ball model: from one ball state, the trajectory forward
// to the robot's virtual hitting plane and through the arm's workspace.
//
// Frames and units: world frame (origin on the floor under the table's centre, x along the
// long axis towards the opponent, the robot at x < 0, y to the robot's left, z up), SI units,
// spin ω in rad/s in the world frame, times on the clock of the ball state.
//
// Model (the truth simulator's, models/ball_flight.h and models/ball_contact.h, with the
// NOMINAL coefficients of `PredictionConfig::ball`; the truth draws its coefficients per serve,
// so the model error is real):
//   ṗ = v,   v̇ = −g e_z − k_D ‖v‖ v + k_M (ω × v),   ω̇ = 0     (k_M := 0 when !use_magnus)
// integrated by classical RK4 (models::FlightStepRk4), `substeps` steps per sample interval dt.
// A zero spin means "unknown" and simply drops the Magnus term.
//
// Table bounce: only the top face, the plane z = table.height within |x| ≤ length/2,
// |y| ≤ width/2. A bounce happens at the τ where the ball's lowest point reaches it,
//   z(τ) − r − table.height = 0,
// found by safeguarded Newton iteration on τ (dz/dτ = v_z), each evaluation an RK4 integration
// of length τ from the segment's start (not an interpolation), to |residual| ≤ 1e-12 m. The
// impulse is models::ApplyBallContact with normal +z, a static surface and the nominal
// table_restitution / table_friction (Nakashima et al. 2010, ball_contact.h); the remainder of
// the interval is then integrated from the post-impact state, so samples stay on the grid
//   samples[i].t = start.t + i·dt.
//
// Net: when the ball's centre crosses x = 0 at height z < table.net_top() + r with
// |y| < table.net_half_width() + r it touches the net; the prediction stops there (Stop::kNet)
// because what the net does to a ball is not worth predicting for striking.
//
// Virtual hitting plane (the anticipation paper's hitting point): x = x_h
// (PredictionConfig::hitting_plane_x), normal to the table's long axis, in front of the robot.
// The crossing is the first instant with x(τ) = x_h while x decreases, found like the bounce
// (Newton on x(τ) − x_h with dx/dτ = v_x, RK4 re-integration from the start of the segment),
// so it is exact to the integrator, not to an interpolant: on a straight line (g = 0, k = 0)
// it is exact to rounding.
//
// Stops (first of): horizon elapsed; the ball has crossed the plane and is beyond it and the
// workspace (x < min(x_h, workspace's smallest x)); its centre is below r (floor; the floor is
// not modelled); it touches the net; kMaxBounces table bounces (a ball that bounces that often
// is not one to strike, and this bounds the loop when the ball comes to rest).
//
// A *valid incoming ball*: moving towards the robot at the start (v_x < 0), exactly one bounce
// on the robot's half (x < 0) before the plane, and the plane crossed. Bounces on the
// opponent's half before it (a served ball) are allowed and reported.
//
// Predict allocates nothing and costs about (horizon-limited samples) × substeps RK4 steps plus
// ~4 RK4 integrations per event; it is meant to run at every new ball state (≥ 200 Hz).

#include <Eigen/Core>
#include <array>
#include <string>

#include "common/enum_names.h"
#include "common/serialize.h"
#include "models/ball_model.h"
#include "models/table.h"
#include "prediction/ball_trajectory.h"

namespace ttbot::prediction {

/// Where the arm can strike, world frame: an axis-aligned box (default: the WAM's hitting
/// region, cpp/world/wam_config.h) or a sphere (e.g. around the shoulder).
/// The workspace's shape.
enum class WorkspaceShape { kBox, kSphere };
inline const auto& EnumNames(WorkspaceShape) {
  static constexpr std::array<common::EnumName<WorkspaceShape>, 2> k = {{{WorkspaceShape::kBox, "box"}, {WorkspaceShape::kSphere, "sphere"}}};
  return k;
}

struct WorkspaceConfig {
  WorkspaceShape shape = WorkspaceShape::kBox;
  std::array<double, 3> box_min = {-1.75, -0.75, 0.8};  ///< [m]
  std::array<double, 3> box_max = {-1.45, 0.75, 1.35};  ///< [m]
  /// Shoulder centre (WamConfig::base_position) [m].
  std::array<double, 3> sphere_center = {-2.0, 0.0, 1.4};
  /// [m]; the arm reaches 0.55 + 0.30 + 0.06 + 0.17 ≈ 1.08 m from the shoulder, less a margin.
  double sphere_radius = 1.0;

  bool Contains(const Eigen::Vector3d& p) const;
  /// Smallest x of the region [m].
  double MinX() const;
  /// box_min < box_max on every axis. Throws std::invalid_argument.
  void Check() const;

  template <class A> void Serialize(A* a) {
    using common::Limits;
    a->Visit("shape", &shape, "workspace region: box or sphere");
    a->Visit("box_min", &box_min, "lower corner of the box, world frame [m]", Limits::Range(-5.0, 5.0));
    a->Visit("box_max", &box_max, "upper corner of the box, world frame [m]", Limits::Range(-5.0, 5.0));
    a->Visit("sphere_center", &sphere_center, "centre of the sphere, world frame [m]", Limits::Range(-5.0, 5.0));
    a->Visit("sphere_radius", &sphere_radius, "radius of the sphere [m]", Limits::Range(0.01, 3.0));
  }
};

struct PredictionConfig {
  double dt = 0.002;            ///< sample interval [s]
  int substeps = 1;             ///< RK4 steps per sample (2 ms RK4 is already ~1e-11 m over 0.6 s)
  double horizon = 1.5;         ///< longest prediction [s]
  bool use_magnus = true;       ///< Magnus term k_M (ω × v) in the model
  models::BallCoefficients ball; ///< nominal coefficients (flight, table contact)
  models::TableConfig table;     ///< table top and net geometry
  double hitting_plane_x = -1.6;  ///< x_h of the virtual hitting plane [m]
  WorkspaceConfig workspace;
  /// Striking points earlier than t_now + min_reaction_time are left out of H [s]; the window
  /// of interest is [t_now + min_reaction_time, start.t + horizon].
  double min_reaction_time = 0.02;

  /// horizon / dt ≤ FlightPrediction::kMaxSamples − 1 and the workspace's Check.
  /// Throws std::invalid_argument.
  void Check() const;

  template <class A> void Serialize(A* a) {
    using common::Limits;
    a->Visit("dt", &dt, "sample interval of the prediction [s]", Limits::Range(1e-4, 0.05));
    a->Visit("substeps", &substeps, "RK4 steps per sample interval [1]", Limits::Range(1, 64));
    a->Visit("horizon", &horizon, "longest prediction [s]", Limits::Range(0.01, 4.0));
    a->Visit("use_magnus", &use_magnus, "include the Magnus force k_M (w x v) in the model");
    a->Visit("ball", &ball, "nominal ball coefficients used by the predictor");
    a->Visit("table", &table, "table geometry used for the bounce and the net");
    a->Visit("hitting_plane_x", &hitting_plane_x, "x of the virtual hitting plane, normal to the long axis [m]",
             Limits::Range(-3.0, 0.0));
    a->Visit("workspace", &workspace, "region of prospective striking points");
    a->Visit("min_reaction_time", &min_reaction_time, "striking points sooner than this after t_now are dropped [s]",
             Limits::Range(0.0, 2.0));
  }
};

/// One table bounce: the state at the impact instant before and after the impulse.
struct TableBounce {
  BallSample in;          ///< velocity and spin before the impulse
  BallSample out;         ///< same t and pos; velocity and spin after
  bool robot_half = false;  ///< contact at x < 0
  int next_sample = 0;    ///< index of the first sample after the bounce
};

/// Output of FlightPredictor::Predict, preallocated by the caller (≈ 160 kB: keep one as a
/// member, not on a realtime stack).
struct FlightPrediction {
  static constexpr int kMaxSamples = 2048;
  static constexpr int kMaxBounces = 4;
  enum class Stop { kHorizon, kPassed, kFloor, kNet, kTooManyBounces };

  std::array<BallSample, kMaxSamples> samples;  ///< samples[i].t = start.t + i dt
  int n_samples = 0;
  std::array<TableBounce, kMaxBounces> bounces;  ///< in time order
  int n_bounces = 0;
  /// Index into `bounces` of the first bounce on the robot's half before the plane, or −1.
  int robot_bounce = -1;
  bool towards_robot = false;  ///< start velocity v_x < 0
  bool crossed_plane = false;
  BallSample crossing;         ///< at x = x_h when crossed_plane
  int crossing_sample = -1;    ///< index of the last sample before the crossing
  bool valid = false;          ///< a valid incoming ball (see the file comment)
  Stop stop = Stop::kHorizon;
};

const char* StopName(FlightPrediction::Stop stop);

class FlightPredictor {
 public:
  /// Checks the config (std::invalid_argument on a bad one).
  explicit FlightPredictor(const PredictionConfig& config);

  /// Predicts from `start` into `*out` (overwritten). Allocation-free.
  void Predict(const BallSample& start, FlightPrediction* out) const;

  const PredictionConfig& config() const { return config_; }

 private:
  // RK4 integration of length `len` in `substeps` equal steps.
  void Advance(double len, models::BallState* s) const;
  // τ ∈ [0, len] with component `axis` of the position equal to `target`, given that it lies
  // on the start's side at τ = 0 and beyond at τ = len; `at` receives the state at τ.
  double FindCrossing(const models::BallState& s, double len, int axis, double target,
                      models::BallState* at) const;

  PredictionConfig config_;
  models::BallCoefficients model_;  // nominal coefficients, k_M = 0 without Magnus
  double passed_x_;                // min(x_h, workspace.MinX())
  int n_steps_;                    // ceil(horizon / dt)
};

}  // namespace ttbot::prediction
