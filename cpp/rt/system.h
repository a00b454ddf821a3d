#pragma once
// ttbot-rt's loop: the simulated world, the controller and the wire, as tasks of one Executive.
//
// Tasks, in tie-break order (a task added earlier runs first when releases coincide, so every
// sensing/control task at time t sees the world at t, before physics advances it):
//   control         500 Hz  stroke sequencer's reference -> inverse-dynamics controller -> arm
//                           torques; publishes TT_ROBOT_STATE, TT_ROBOT_RACKET; feeds the judge
//   ball_cameras    200 Hz  publishes TT_BALL_TRUTH; each ball camera's candidates (TT_BALL_DETECTIONS),
//                           the triangulated point (TT_BALL_POSITION) and the filter's state
//                           (TT_BALL_STATE) from perception/ball_pipeline.h (or truth plus noise
//                           when perception.ball_source says so), then replans the stroke from
//                           that state (planning/strike_planner.h) and publishes TT_STRIKE_PLAN
//   racket_cameras   60 Hz  publishes TT_OPPONENT_RACKET_TRUTH and TT_OPPONENT_RACKET: the estimate of
//                           the frame set exposed at the previous racket tick (rt/racket_perception.h,
//                           on its own thread; stamped with its exposure time), or truth plus noise;
//                           between the two frame sets swaps in a CRF model pushed over LCM and
//                           publishes TT_MODEL_STATUS (rt/live_models.h)
//   stats             1 Hz  publishes TT_LOOP_STATS
//   physics        1000 Hz  advances the world by one step (arm, ball, launcher); reports ball
//                           contacts to the stroke judge and publishes TT_STROKE_RESULT when a
//                           flight ends
// Between ticks: TT_CONTROL commands (start/stop serving, serve, shutdown) and, on the fast
// clock, back-pressure on the publisher so that no message is ever dropped there.

#include <atomic>
#include <array>
#include <memory>
#include <string>
#include <vector>

#include <ttbot_msgs/ball_detections_t.hpp>
#include <ttbot_msgs/ball_position_t.hpp>
#include <ttbot_msgs/ball_state_t.hpp>
#include <ttbot_msgs/loop_stats_t.hpp>
#include <ttbot_msgs/opponent_stroke_t.hpp>
#include <ttbot_msgs/rally_t.hpp>
#include <ttbot_msgs/robot_state_t.hpp>
#include <ttbot_msgs/strike_plan_t.hpp>
#include <ttbot_msgs/stroke_result_t.hpp>

#include "common/random.h"
#include "control/inverse_dynamics_controller.h"
#include "imaging/projected_ball_camera.h"
#include "perception/ball_pipeline.h"
#include "rt/ball_camera_frames.h"
#include "rt/racket_perception.h"
#include "rt/executive.h"
#include "rt/live_models.h"
#include "rt/system_config.h"
#include "wire/command_listener.h"
#include "wire/publisher.h"
#include "opponent/rally_referee.h"
#include "planning/strike_planner.h"
#include "world/stroke_judge.h"
#include "world/world.h"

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
};

class System {
 public:
  explicit System(const SystemConfig& config, const RunOptions& options = {});
  ~System();

  /// Runs for config.executive.duration_s (0: until stopped) or until *stop or a shutdown command.
  void Run(const std::atomic<bool>* stop);

  /// Summary of the last run as JSON: sim_time_s, wall_time_s, tasks{...}, messages, world.
  std::string SummaryJson() const;
  /// Human-readable table of the task statistics.
  std::string SummaryText() const;

  const Executive& executive() const { return executive_; }
  const world::World& world() const { return *world_; }
  const wire::Publisher& publisher() const { return *publisher_; }
  double max_abs_torque_ratio() const { return max_torque_ratio_; }
  const StrokeTotals& strokes() const { return strokes_; }
  const RallyTotals& rallies() const { return rallies_; }
  const planning::StrikePlanner& planner() const { return *planner_; }
  LiveModels& models() { return *models_; }  // [models pushed over LCM]

 private:
  void Control(const Tick& tick);
  void BallCameras(const Tick& tick);
  void RacketCameras(const Tick& tick);
  void Stats(const Tick& tick);
  void Physics(const Tick& tick);
  void PublishPlan(const planning::StrikePlan& plan);
  void SetUpPerception();
  void PerceiveBall(prediction::BallSample* est, int* flight_id, bool* have_state);
  void PublishDetections(int64_t utime, const perception::CameraCandidates* candidates);
  void SenseBallTruthPlusNoise(prediction::BallSample* est, bool* have_state);
  void FinishStroke();
  void PublishOpponent();
  int IncomingBall() const;
  void FillLoopStats(ttbot_msgs::loop_stats_t* msg) const;
  int64_t utime() const;

  SystemConfig config_;
  RunOptions options_;
  std::unique_ptr<world::World> world_;
  std::unique_ptr<world::MujocoModel> arm_model_;
  std::unique_ptr<control::InverseDynamicsController> controller_;
  std::unique_ptr<wire::Publisher> publisher_;
  std::unique_ptr<wire::CommandListener> commands_;
  Executive executive_;
  common::Rng sensing_rng_;
  ttbot_msgs::robot_state_t robot_state_;
  ttbot_msgs::loop_stats_t loop_stats_;
  std::unique_ptr<planning::StrikePlanner> planner_;
  std::unique_ptr<world::StrokeJudge> judge_;
  // Ball perception: cameras as calibrated (perception's view) and the simulated cameras.
  static constexpr int kMaxCandidates = 8;
  std::vector<perception::CameraModel> ball_cameras_;
  std::vector<std::unique_ptr<imaging::ProjectedBallCamera>> projected_cameras_;
  std::unique_ptr<perception::BallPipeline> ball_pipeline_;
  std::vector<std::array<perception::BallDetection, kMaxCandidates>> candidates_;
  std::vector<perception::CameraCandidates> camera_candidates_;
  std::vector<int64_t> frame_seq_;
  ttbot_msgs::ball_detections_t detections_msg_{};
  ttbot_msgs::ball_position_t position_msg_{};
  ttbot_msgs::ball_state_t state_msg_{};
  std::unique_ptr<RacketPerception> racket_perception_;  // null: truth plus noise
  std::unique_ptr<BallCameraFrames> ball_frames_;        // ball_source "images"
  std::unique_ptr<LiveModels> models_;                   // [models pushed over LCM]
  ttbot_msgs::strike_plan_t plan_msg_;
  ttbot_msgs::stroke_result_t result_msg_;
  StrokeTotals strokes_;
  std::unique_ptr<opponent::RallyReferee> referee_;  // null unless world.opponent.enabled
  ttbot_msgs::opponent_stroke_t opponent_stroke_msg_;
  ttbot_msgs::rally_t rally_msg_;
  RallyTotals rallies_;
  int judged_flight_ = 0;       // incoming ball the judge follows (0: none)
  bool judge_open_ = false;     // a result is still to be published for judged_flight_
  int64_t contacts_seen_[6] = {0, 0, 0, 0, 0, 0};
  double max_torque_ratio_ = 0.0;
  int64_t last_status_wall_ns_ = 0;
  int64_t run_wall_start_ns_ = 0;
};

}  // namespace ttbot::rt
