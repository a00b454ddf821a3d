#pragma once
// ttbot-rt's loop: the robot (robot/robot.h) bound to the simulated world through its ports
// (rt/sim_ports.h), the referee and the stroke judge, as tasks of one Executive. System is wiring:
// the robot's work is the robot's; what is here is the simulator's side and the bookkeeping.
//
// Tasks, in tie-break order (a task added earlier runs first when releases coincide, so every
// sensing/control task at time t sees the world at t, before physics advances it):
//   control         500 Hz  Robot::Control (arm state -> reference -> torques); the judge samples
//                           the ball and the robot's racket (truth); publishes TT_ROBOT_RACKET
//   ball_cameras    200 Hz  publishes TT_BALL_TRUTH; Robot::BallCameras (detections, point, filter,
//                           replanning); a used plan tells the judge the ball velocity it asked for
//   racket_cameras   60 Hz  publishes TT_OPPONENT_RACKET_TRUTH; Robot::RacketCameras
//   stats             1 Hz  publishes TT_LOOP_STATS
//   physics        1000 Hz  advances the world by one step (arm, ball, launcher, referee);
//                           reports ball contacts to the stroke judge and publishes TT_STROKE_RESULT
//                           when a stroke is decided, TT_OPPONENT_STROKE and TT_RALLY
// Between ticks: TT_CONTROL commands (start/stop serving, serve, shutdown) and, on the fast
// clock, back-pressure on the publisher so that no message is ever dropped there.
// With executive.control_thread (realtime clock) the control task runs on a thread of its own,
// alone on executive.cpu, one priority above the rest; its ticks and the others' take turns under
// the executive's tick lock, so the order above holds for each thread, not between them.

#include <atomic>
#include <stdexcept>
#include <array>
#include <memory>
#include <string>
#include <vector>

#include <ttbot_msgs/ball_truth_t.hpp>
#include <ttbot_msgs/loop_stats_t.hpp>
#include <ttbot_msgs/opponent_stroke_t.hpp>
#include <ttbot_msgs/rally_t.hpp>
#include <ttbot_msgs/stroke_result_t.hpp>

#include "robot/robot.h"
#include "rt/executive.h"
#include "rt/live_models.h"
#include "rt/outcome_episode.h"
#include "rt/sim_ports.h"
#include "rt/system_config.h"
#include "sim/opponent/rally_referee.h"
#include "sim/world/stroke_judge.h"
#include "sim/world/world.h"
#include "wire/command_listener.h"
#include "wire/publisher.h"

namespace ttbot::rt {

/// Outcomes of the robot's strokes over a run (one per incoming ball judged).
struct StrokeTotals {
  int64_t judged = 0;
  int64_t hit = 0;
  int64_t over_net = 0;
  int64_t returned = 0;
  int64_t refused = 0;         ///< flights whose plan was refused as unsafe
  double reward_sum = 0.0;
  double landing_error_sum = 0.0;  ///< over returned balls, ‖landing − target‖ [m]
  double min_distance_sum = 0.0;   ///< [m]
};

/// Rallies against the simulated opponent over a run.
struct RallyTotals {
  int64_t rallies = 0;
  int64_t opponent_strokes = 0;
  int64_t robot_returns = 0;
  int64_t ended_by[4] = {0, 0, 0, 0};  ///< index = RallyRecord::End
};

struct RunOptions {
  std::string log_path;          ///< LCM event log of everything published; "" for none
  double status_interval_s = 0;  ///< > 0: one status line on stderr per interval (wall clock)
  /// false: no TT_CONTROL or model listener (their threads poll with a 50 ms timeout, which a
  /// run's end waits for: the outcome episodes, thousands of short runs, go without them)
  bool listen = true;
  /// false: nothing is sent on the wire (wire::Publisher::DiscardAll), unless log_path is set.
  /// Needs listen false (the listeners share the publisher's LCM). The outcome episodes' results
  /// are read from the System, so their messages would go to no one.
  bool publish = true;
};

class System {
 public:
  explicit System(const SystemConfig& config, const RunOptions& options = {});
  ~System();

  /// Runs for config.executive.duration_s (0: until stopped) or until *stop or a shutdown command.
  void Run(const std::atomic<bool>* stop);

  /// Makes the next Run one outcome episode (rt/outcome_episode.h): call before Run. Needs the
  /// launcher's world (no opponent); the launcher does not serve. Throws std::invalid_argument.
  void SetEpisode(const OutcomeEpisode& episode);
  /// What the episode's run gave (valid after Run).
  const OutcomeEpisodeResult& episode_result() const { return episode_result_; }

  /// Summary of the last run as JSON: sim_time_s, wall_time_s, tasks{...}, messages, world.
  std::string SummaryJson() const;
  /// Human-readable table of the task statistics.
  std::string SummaryText() const;

  const Executive& executive() const { return executive_; }
  const sim::World& world() const { return *world_; }
  const wire::Publisher& publisher() const { return *publisher_; }
  const robot::Robot& robot() const { return *robot_; }
  double max_abs_torque_ratio() const { return robot_->max_abs_torque_ratio(); }
  const StrokeTotals& strokes() const { return strokes_; }
  const RallyTotals& rallies() const { return rallies_; }
  const planning::StrikePlanner& planner() const { return robot_->planner(); }
  /// The live models (RunOptions::listen; throws std::logic_error without them).
  LiveModels& models() {
    if (!models_) throw std::logic_error("System::models: a run without listeners (RunOptions::listen false)");
    return *models_;
  }

 private:
  // The simulated operator's RESET of a safety fault (executive.operator_reset_s).
  void OperatorReset();
  double rest_since_ = -1.0;  // sim time the faulted arm came to rest (−1: not resting in a fault)
  void Control(const Tick& tick);
  void BallCameras(const Tick& tick);
  void RacketCameras(const Tick& tick);
  void Stats(const Tick& tick);
  void Physics(const Tick& tick);
  void MakePorts();
  robot::RobotConfig MakeRobotConfig() const;
  void FinishStroke();
  void PublishOpponent();
  int IncomingBall() const;
  void FillLoopStats(ttbot_msgs::loop_stats_t* msg) const;
  bool lockstep() const { return executive_.mode() == ClockMode::kFast; }
  void EpisodeBeforeStep();
  void EpisodeAfterStep(const models::BallState& ball_before);
  /// The judge's part of a physics step: a new incoming ball, the step's contacts, the verdict.
  void JudgeStep();
  bool EpisodeVerdictSettled() const;
  /// executive.serve_hold: waits (the world's clock still) until a striking database pushed after
  /// the last stroke's result has been accepted (one lost result costs one timeout, not the run),
  /// swapping it in here (the selector is idle between ticks).
  void HoldServe();
  /// executive.result_hold: waits (the world's clock still) until a policy pushed after the stroke
  /// result just published has been accepted, swapping it in here, at this step of the world (a
  /// lost result or push costs one timeout, not the run).
  void HoldResult();
  void EpisodeFlyAlone();

  SystemConfig config_;
  RunOptions options_;
  std::unique_ptr<sim::World> world_;
  std::unique_ptr<wire::Publisher> publisher_;
  std::unique_ptr<wire::CommandListener> commands_;
  Executive executive_;
  // The robot's ports, bound to the world.
  std::unique_ptr<SimClock> clock_;
  std::unique_ptr<SimArm> arm_;
  std::unique_ptr<robot::BallCameraPort> ball_cameras_;     // null: truth plus noise
  std::unique_ptr<SimOpponentCameras> opponent_cameras_;    // null: truth plus noise
  std::unique_ptr<SimSensing> sensing_;
  std::unique_ptr<SimTruth> truth_;
  std::unique_ptr<robot::Robot> robot_;
  std::unique_ptr<LiveModels> models_;
  // The simulator's side.
  std::unique_ptr<sim::StrokeJudge> judge_;
  std::unique_ptr<sim::RallyReferee> referee_;  // null unless world.opponent.enabled
  ttbot_msgs::ball_truth_t truth_msg_{};
  ttbot_msgs::loop_stats_t loop_stats_;
  ttbot_msgs::stroke_result_t result_msg_;
  ttbot_msgs::opponent_stroke_t opponent_stroke_msg_;
  ttbot_msgs::rally_t rally_msg_;
  StrokeTotals strokes_;
  int64_t striking_accepted_at_judge_ = 0;  // striking databases accepted when the last stroke was judged
  RallyTotals rallies_;
  int judged_flight_ = 0;       // incoming ball the judge follows (0: none), the simulator's count
  int judged_robot_flight_ = 0; // the robot's flight id of it (0: not perceived yet)
  double judge_open_t_ = 0.0;   // when it started [s]
  bool judge_open_ = false;     // a result is still to be published for judged_flight_
  int64_t contacts_seen_[6] = {0, 0, 0, 0, 0, 0};
  // An outcome episode (SetEpisode), if this run is one.
  bool episode_on_ = false, episode_ball_in_ = false, episode_done_ = false;
  OutcomeEpisode episode_;
  OutcomeEpisodeResult episode_result_;
  int episode_flight_ = 0;  // the world's flight id of the episode's ball
  int64_t last_status_wall_ns_ = 0;
  int64_t run_wall_start_ns_ = 0;
};

}  // namespace ttbot::rt
