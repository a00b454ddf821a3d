#pragma once
// The robot: everything ttbot-rt does that a real WAM player does, reaching the world only
// through its ports (robot/ports.h) and the wire. The wiring (rt/system.h) calls its tasks from the
// executive, in this order at coinciding times:
//
//   Control()        500 Hz  arm state -> stroke reference (planner) -> inverse-dynamics torques
//                            -> arm; publishes TT_ROBOT_STATE, TT_ROBOT_COMMAND
//   BallCameras()    200 Hz  the ball cameras' frame set -> association, triangulation, filter
//                            (perception/ball_pipeline.h), or an external ball state -> replan the
//                            stroke; publishes TT_BALL_DETECTIONS, TT_BALL_POSITION, TT_BALL_STATE,
//                            TT_STRIKE_PLAN
//   RacketCameras()   60 Hz  the racket estimate of the frame set exposed at the previous racket
//                            tick (robot/racket_tracking.h, its own thread), then the next frame
//                            set; or an external racket pose; publishes TT_OPPONENT_RACKET; then,
//                            while an incoming ball is open (robot/incoming_ball.h: from the
//                            opponent's swing on), the target prediction at every racket frame
//                            (TT_TARGET_PREDICTION while a model is in use: from the frame's racket
//                            pose and the latest ball state exposed at or before it) and, until
//                            the policy has moved, a decision step
//   OnStrokeOutcome()        the outcome hook: to the policy and the selector
//
// Beside its tasks it computes each stroke's reward from its own data (robot/own_stroke_reward.h):
// the control tick's forward kinematics and the ball cameras' estimate.
//
// Decision steps (TT_DECISION): at every racket frame of the decision window and at every ball
// state of a ball coming towards the robot, until the policy moves. Every robot-side message
// about one incoming ball carries its robot flight id (robot/incoming_ball.h).
//
// Allocation-free in its tasks after construction.

#include <memory>
#include <vector>

#include <ttbot_msgs/ball_detections_t.hpp>
#include <ttbot_msgs/ball_position_t.hpp>
#include <ttbot_msgs/ball_state_t.hpp>
#include <ttbot_msgs/decision_t.hpp>
#include <ttbot_msgs/fault_t.hpp>
#include <ttbot_msgs/racket_pose_t.hpp>
#include <ttbot_msgs/robot_command_t.hpp>
#include <ttbot_msgs/robot_state_t.hpp>
#include <ttbot_msgs/strike_plan_t.hpp>
#include <ttbot_msgs/target_prediction_t.hpp>

#include "control/inverse_dynamics_controller.h"
#include "control/safety_supervisor.h"
#include "robot/robot_safety_config.h"
#include "models/mujoco_model.h"
#include "models/racket_geometry.h"
#include "models/table.h"
#include "models/wam_config.h"
#include "perception/ball_pipeline.h"
#include "perception/camera_model.h"
#include "planning/strike_planner.h"
#include "prediction/target_predictor.h"
#include "robot/ball_state_history.h"
#include "robot/incoming_ball.h"
#include "robot/own_stroke_reward.h"
#include "robot/ports.h"
#include "robot/racket_tracking.h"
#include "wire/publisher.h"

namespace ttbot::robot {

/// What the robot knows of itself and its world, and how its stages are set.
struct RobotConfig {
  models::TableConfig table;
  models::RacketGeometry racket;
  models::WamConfig wam;
  double ball_radius = 0.02;  ///< [m]
  double control_dt = 0.002;  ///< of the controller's dynamics model [s]
  double control_period = 0.002;  ///< of the control task [s] (the supervisor's watchdog)
  RobotSafetyConfig safety;
  control::ControllerConfig controller;
  planning::StrikeConfig strike;
  prediction::StrikingRewardConfig reward;  ///< the striking-point paper's reward (own_stroke_reward.h)
  perception::BallPipelineConfig ball;
  RacketTrackingConfig racket_tracking;
  perception::SwingDetectorConfig swing;
  std::vector<perception::CameraModel> ball_cameras;      ///< as calibrated
  std::vector<perception::CameraModel> opponent_cameras;  ///< as calibrated
  uint64_t seed = 1;
};

/// The ports the robot runs on. Exactly one of ball_cameras / ball_state and at most one of
/// opponent_cameras / racket_pose is given; truth only for an evaluation policy (the oracle).
struct RobotPorts {
  Clock* clock = nullptr;
  ArmPort* arm = nullptr;
  BallCameraPort* ball_cameras = nullptr;
  BallStateSource* ball_state = nullptr;
  OpponentCameraPort* opponent_cameras = nullptr;
  RacketPoseSource* racket_pose = nullptr;
  const EvaluationTruth* truth = nullptr;
};

/// The robot's parts a model pushed while it runs replaces (rt/live_models.h).
struct SwappableParts {
  RacketTracking* racket_tracking = nullptr;  ///< null with an external racket pose
  std::unique_ptr<prediction::TargetPredictor>* target_predictor = nullptr;  ///< never null
  std::unique_ptr<decision::PreparationPolicy>* policy = nullptr;  ///< the planner's; never null
  std::unique_ptr<prediction::StrikingPointSelector>* selector = nullptr;  ///< the planner's; never null
};

/// Models that arrive while the robot runs, swapped in where each is idle: called once per racket
/// tick, with the racket tracking between collecting one frame set and submitting the next (its
/// worker idle), or at the tick's start with an external racket pose; in both cases before the
/// tick's target prediction and decision step, which run on the loop's thread (so the predictor
/// and the preparation policy are idle then too; so is the striking-point selector, which the ball
/// tick uses on the same thread).
/// One hook for every kind: the swap is an exchange of pointers (a tracker's, or the target
/// predictor's unique_ptr with the built one's), the old model handed back to be freed off the
/// loop. Must not allocate, free or block.
class ModelUpdates {
 public:
  virtual ~ModelUpdates() = default;
  virtual void BetweenFrames(const SwappableParts& parts, double now) = 0;
};

/// The robot's exchangeable parts, injected (planning/configured_parts.h makes the ones a config
/// names; learned ones arrive as models).
struct RobotParts {
  std::unique_ptr<decision::PreparationPolicy> policy;
  std::unique_ptr<prediction::StrikingPointSelector> selector;
  std::unique_ptr<prediction::TargetPredictor> target_predictor;  ///< null: NoTargetPredictor
};

class Robot {
 public:
  /// Throws std::invalid_argument on a bad config or missing ports or parts.
  Robot(const RobotConfig& config, const RobotPorts& ports, RobotParts parts, wire::Publisher* publisher);
  ~Robot();

  void Control();
  /// `lockstep`: wait for frames still being processed (fast clock). Returns true when it made a
  /// plan (see planner().plan()).
  bool BallCameras(bool lockstep);
  void RacketCameras(bool lockstep);
  /// The outcome hook: how the stroke for robot flight outcome.flight_id ended.
  void OnStrokeOutcome(const prediction::StrokeOutcomeReport& outcome);
  /// A RESET command: leaves the supervisor's fault state once the arm is at rest and returns to
  /// the awaiting pose; publishes the cleared TT_FAULT. False while the arm is still moving (the
  /// fault stays).
  bool Reset();
  const control::SafetySupervisor& supervisor() const { return *supervisor_; }

  /// An experiment's forced reaction (planning::StrikePlanner::SchedulePreparation).
  void SchedulePreparation(decision::PreparationPose pose, double t) { planner_->SchedulePreparation(pose, t); }

  const planning::StrikePlanner& planner() const { return *planner_; }
  const control::ControllerOutput& control_output() const { return controller_->output(); }
  /// Largest |torque| / limit commanded so far.
  double max_abs_torque_ratio() const { return max_torque_ratio_; }
  const IncomingBall& incoming() const { return incoming_; }
  int64_t decisions_published() const { return decisions_; }
  /// The racket tracking (null with an external racket pose).
  const RacketTracking* racket_tracking() const { return racket_tracking_.get(); }
  /// Where pushed models come from (null: none; not owned).
  void set_model_updates(ModelUpdates* updates) { model_updates_ = updates; }
  /// The planner's selector slot, for a held serve's swap (rt/system.h: HoldServe).
  std::unique_ptr<prediction::StrikingPointSelector>* selector_slot() { return planner_->selector_slot(); }
  /// The planner's policy slot, for a held stroke result's swap (rt/system.h: HoldResult).
  std::unique_ptr<decision::PreparationPolicy>* policy_slot() { return planner_->policy_slot(); }
  /// The target predictor in use (NoTargetPredictor until a model is loaded or pushed).
  const prediction::TargetPredictor& target_predictor() const { return *target_predictor_; }
  int64_t target_predictions_published() const { return target_predictions_; }
  /// The striking-point paper's reward of the stroke for robot flight `flight_id`, from the robot's
  /// own data (invalid: no plan was made for it, or it is older than the last but one).
  OwnStrokeRewardResult own_reward(int flight_id) const { return own_reward_.Result(flight_id); }
  /// The ball pipeline (null with an external ball state).
  const perception::BallPipeline* ball_pipeline() const { return ball_pipeline_.get(); }

 private:
  bool PerceiveBall(double now, bool lockstep, prediction::BallSample* est, int* flight_id);
  bool SenseBall(double now, prediction::BallSample* est, int* flight_id);
  void PublishDetections(const BallFrameSet& set);
  void PublishFault(bool active, double t);
  // The decision context at t: everything but the ball-path fields the planner fills in.
  void FillDecisionContext(double t, decision::DecisionInput* in) const;
  void PublishDecision();
  // The target prediction at a racket frame of an open incoming ball, published while a model is in use.
  void PredictTarget(double frame_t, bool seen);
  void OnRacketSeen(double t, const Eigen::Vector3d& center, const Eigen::Vector3d& normal,
                    const Eigen::Vector3d& velocity, double confidence);

  RobotConfig config_;
  RobotPorts ports_;
  wire::Publisher* publisher_;
  std::unique_ptr<models::MujocoModel> arm_model_;  // the controller's own dynamics model of the arm
  std::unique_ptr<control::InverseDynamicsController> controller_;
  std::unique_ptr<control::SafetySupervisor> supervisor_;
  kinematics::JointVector q_des_ = kinematics::JointVector::Zero(), qd_des_ = kinematics::JointVector::Zero(),
                          qdd_des_ = kinematics::JointVector::Zero(), command_ = kinematics::JointVector::Zero();
  double last_ball_t_ = -1e9;  // exposure of the newest ball state [s]
  double last_camera_tick_t_ = -1e9;  // clock at the last ball camera tick [s]
  std::unique_ptr<planning::StrikePlanner> planner_;
  std::unique_ptr<perception::BallPipeline> ball_pipeline_;
  std::unique_ptr<RacketTracking> racket_tracking_;
  ModelUpdates* model_updates_ = nullptr;
  std::unique_ptr<prediction::TargetPredictor> target_predictor_;
  IncomingBall incoming_;
  OwnStrokeReward own_reward_;
  // What the decision context is made of, as last perceived.
  bool have_racket_ = false;
  double racket_t_ = 0.0, racket_confidence_ = 0.0;
  Eigen::Vector3d racket_center_ = Eigen::Vector3d::Zero(), racket_normal_ = -Eigen::Vector3d::UnitX(),
                  racket_velocity_ = Eigen::Vector3d::Zero();
  bool have_ball_ = false;
  Eigen::Vector3d ball_pos_ = Eigen::Vector3d::Zero(), ball_vel_ = Eigen::Vector3d::Zero();
  BallStateHistory ball_history_;  // as published on TT_BALL_STATE, for the target prediction's pairing
  prediction::TargetPrediction target_;
  int64_t target_predictions_ = 0;
  decision::DecisionInput context_;
  int64_t decisions_ = 0;
  std::vector<int64_t> frame_seq_;
  double max_torque_ratio_ = 0.0;
  ttbot_msgs::robot_state_t robot_state_{};
  ttbot_msgs::robot_command_t robot_command_{};
  ttbot_msgs::ball_detections_t detections_msg_{};
  ttbot_msgs::ball_position_t position_msg_{};
  ttbot_msgs::ball_state_t state_msg_{};
  ttbot_msgs::strike_plan_t plan_msg_{};
  ttbot_msgs::racket_pose_t racket_msg_{};
  ttbot_msgs::decision_t decision_msg_{};
  ttbot_msgs::target_prediction_t target_msg_{};
  ttbot_msgs::fault_t fault_msg_{};
};

}  // namespace ttbot::robot
