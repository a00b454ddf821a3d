#pragma once
// The simulated world: MuJoCo for the torque-controlled WAM (and the scene that cameras see),
// BallSimulator for the ball's truth physics, the ball launcher, and the opponent's racket.
//
// One Step() advances everything by dt:
//   racket pose at t (cached)  ->  mj_step (arm torques held)  ->  mj_kinematics  ->  pose at t+dt
//   ball: BallSimulator::Step(dt) swept against table, net, floor and both rackets moving
//         between their poses at t and t+dt; contacts update last_contact / in_play
//   launcher: at each serve time (while serving) the ball restarts with new drawn coefficients
// The ball is a mocap body in MuJoCo (for rendering); its physics is ours (see ball_simulator.h).
// Step() allocates nothing.

#include <mujoco/mujoco.h>

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <memory>

#include "kinematics/wam_dh.h"
#include "models/mujoco_model.h"
#include "sim/shared_models.h"
#include "sim/world/ball_simulator.h"
#include "sim/world/launcher.h"
#include "sim/world/world_config.h"

namespace ttbot::sim {

using Vector7d = kinematics::JointVector;

/// Whether the ball's path over one step, from `prev` to `cur`, crosses x = plane_x towards the
/// robot (−x); then *a ∈ (0, 1] is where inside the step, linearly (the path's curvature over a
/// 1 ms step is ~5 um). The rule of TruthPlaneCrossing and of the outcome episodes' replay check.
inline bool CrossesPlane(const BallState& prev, const BallState& cur, double plane_x, double* a) {
  if (!(prev.pos.x() > plane_x && cur.pos.x() <= plane_x && cur.vel.x() < 0)) return false;
  *a = (prev.pos.x() - plane_x) / (prev.pos.x() - cur.pos.x());
  return true;
}

struct ArmState {
  Vector7d q = Vector7d::Zero();   ///< [rad]
  Vector7d qd = Vector7d::Zero();  ///< [rad/s]
};

struct RacketState {
  Eigen::Vector3d center = Eigen::Vector3d::Zero();
  Eigen::Quaterniond orientation = Eigen::Quaterniond::Identity();  ///< blade -> world, normal = z
  Eigen::Vector3d normal = Eigen::Vector3d::UnitZ();
  Eigen::Vector3d velocity = Eigen::Vector3d::Zero();
  Eigen::Vector3d angular_velocity = Eigen::Vector3d::Zero();
};

/// Values of ttbot_msgs::ball_truth_t::CONTACT_*.
enum class Contact { kNone = 0, kTable = 1, kRobotRacket = 2, kOpponentRacket = 3, kNet = 4, kFloor = 5 };

struct BallTruth {
  BallState state;
  BallCoefficients coefficients;
  int flight_id = 0;   ///< 0 before the first serve
  bool in_play = false;
  Contact last_contact = Contact::kNone;
};

class World {
 public:
  static constexpr int kRobotRacketId = 0;
  static constexpr int kOpponentRacketId = 1;

  /// dt: physics step [s]. Throws std::invalid_argument / std::runtime_error on a bad config.
  World(const WorldConfig& config, double dt, uint64_t seed);
  ~World();
  World(const World&) = delete;
  World& operator=(const World&) = delete;

  void Step();
  /// Advances the ball alone by one step: no arm, no rackets (the ball can touch the table, the
  /// net and the floor only). For the end of an outcome episode, once nothing the robot does can
  /// change the stroke's verdict (rt/outcome_episode.h); the arm is left where it was.
  void StepBallAlone();

  double time() const { return steps_ * dt_; }
  int64_t steps() const { return steps_; }
  double dt() const { return dt_; }

  /// Motor torques [N m], held until the next call (zero-order hold).
  void SetArmTorque(const Vector7d& tau);
  const ArmState& arm() const { return arm_; }
  const RacketState& robot_racket() const { return robot_racket_; }
  const RacketState& opponent_racket() const { return opponent_racket_; }
  /// Moves the opponent's racket (mocap) to a new pose at the end of the next step.
  void SetOpponentRacketTarget(const Eigen::Vector3d& center, const Eigen::Quaterniond& orientation);

  const BallTruth& ball() const { return ball_; }
  int flight_id() const { return ball_.flight_id; }
  /// Serves now (the launcher's next draw), whether or not serving is enabled.
  void ServeNow();
  /// A launcher serve falls in the next Step().
  bool serve_due_next_step() const { return serving_ && time() + dt_ + 1e-12 >= next_serve_.time; }
  /// Enables or pauses the launcher's periodic serves.
  void set_serving(bool on) { serving_ = on; }
  /// false: the ball flies through the robot's racket (the robot "out of the way": the outcome
  /// episodes' replay check, rt/outcome_episode.h). Default true.
  void set_robot_racket_solid(bool solid) { robot_racket_solid_ = solid; }
  /// Puts the ball in a given state as a new flight (tests, scripted scenes).
  void SetBall(const BallState& state, const BallCoefficients& coefficients);

  /// Simulator truth, for evaluation (the oracle policy, stroke judging) only: flies a copy of
  /// the ball from its current true state, with this serve's drawn coefficients and no
  /// rackets, until its centre crosses x = plane_x moving towards the robot. Returns false
  /// if it does not within horizon_s. Allocation-free (~0.3 us per simulated ms).
  /// `robot_half_bounces`, when given, receives the number of table bounces at x < 0 before the
  /// crossing (a ball for the robot to strike has exactly one).
  bool TruthPlaneCrossing(double plane_x, double horizon_s, double* t, Eigen::Vector3d* pos,
                          Eigen::Vector3d* vel, int* robot_half_bounces = nullptr) const;

  /// Number of ball contacts so far, by kind (index = Contact value).
  int64_t contacts(Contact kind) const { return contact_counts_[static_cast<int>(kind)]; }

  const mjModel* model() const { return model_->model(); }
  const mjData* data() const { return data_; }
  const WorldConfig& config() const { return config_; }

 private:
  void ReadArm();
  RacketState ReadRobotRacket() const;
  void StartFlight(const sim::Serve& serve);
  /// Books a step's ball contacts and takes the ball simulator's new state.
  void CountContacts(const ContactEvent* events, int n);

  WorldConfig config_;
  double dt_;
  std::unique_ptr<MujocoModel> model_;
  mjData* data_ = nullptr;
  int racket_site_ = -1;
  int ball_mocap_ = -1;
  int opponent_mocap_ = -1;
  BallSimulator ball_sim_;
  BallLauncher launcher_;
  sim::Serve next_serve_;
  bool serving_ = true;
  bool robot_racket_solid_ = true;
  int64_t steps_ = 0;
  ArmState arm_;
  RacketState robot_racket_;
  RacketState opponent_racket_;
  Eigen::Vector3d opponent_target_center_;
  Eigen::Quaterniond opponent_target_orientation_;
  BallTruth ball_;
  int64_t contact_counts_[6] = {0, 0, 0, 0, 0, 0};
};

}  // namespace ttbot::sim
