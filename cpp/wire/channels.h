#pragma once
// LCM channel names: the one list, used by ttbot-rt and exposed to Python as
// ttbot._core.CHANNELS (name -> message type).

namespace ttbot::wire {

struct ChannelInfo {
  const char* name;
  const char* type;  ///< LCM type in package ttbot_msgs
  const char* what;
};

inline constexpr const char kBallTruth[] = "TT_BALL_TRUTH";
inline constexpr const char kBallDetections[] = "TT_BALL_DETECTIONS";
inline constexpr const char kBallPosition[] = "TT_BALL_POSITION";
inline constexpr const char kBallState[] = "TT_BALL_STATE";
inline constexpr const char kOpponentRacket[] = "TT_OPPONENT_RACKET";
inline constexpr const char kOpponentRacketTruth[] = "TT_OPPONENT_RACKET_TRUTH";
inline constexpr const char kOpponentStroke[] = "TT_OPPONENT_STROKE";
inline constexpr const char kRally[] = "TT_RALLY";
inline constexpr const char kRobotRacket[] = "TT_ROBOT_RACKET";
inline constexpr const char kRobotState[] = "TT_ROBOT_STATE";
inline constexpr const char kRobotCommand[] = "TT_ROBOT_COMMAND";
inline constexpr const char kDecision[] = "TT_DECISION";
inline constexpr const char kTargetPrediction[] = "TT_TARGET_PREDICTION";
inline constexpr const char kStrikePlan[] = "TT_STRIKE_PLAN";
inline constexpr const char kStrokeResult[] = "TT_STROKE_RESULT";
inline constexpr const char kLoopStats[] = "TT_LOOP_STATS";
inline constexpr const char kControl[] = "TT_CONTROL";
inline constexpr const char kFault[] = "TT_FAULT";
inline constexpr const char kModelRacketTracker[] = "TT_MODEL_RACKET_TRACKER";
inline constexpr const char kModelGp[] = "TT_MODEL_GP";
inline constexpr const char kModelPolicy[] = "TT_MODEL_POLICY";
inline constexpr const char kModelStriking[] = "TT_MODEL_STRIKING";
inline constexpr const char kModelStatus[] = "TT_MODEL_STATUS";

inline constexpr ChannelInfo kChannels[] = {
    {kBallTruth, "ball_truth_t", "simulator truth of the ball (sim only)"},
    {kBallDetections, "ball_detections_t", "ball candidates of one camera frame"},
    {kBallPosition, "ball_position_t", "triangulated 3D ball point"},
    {kBallState, "ball_state_t", "ball state estimate that feeds the planner"},
    {kOpponentRacket, "racket_pose_t", "opponent racket pose as perception reports it"},
    {kOpponentRacketTruth, "racket_pose_t", "opponent racket pose, simulator truth (sim only)"},
    {kOpponentStroke, "opponent_stroke_t", "each opponent stroke: target, phases, true hitting point (sim only)"},
    {kRally, "rally_t", "each rally's outcome (sim only)"},
    {kRobotRacket, "racket_pose_t", "robot racket pose from forward kinematics"},
    {kRobotState, "robot_state_t", "arm state at the control rate"},
    {kRobotCommand, "robot_command_t", "torques commanded to the arm and the reference they track"},
    {kDecision, "decision_t", "preparation decision steps: state, action, exploration, policy version"},
    {kTargetPrediction, "target_prediction_t", "GP target prediction (mean, variance of X and Z) at every racket frame of an incoming ball"},
    {kStrikePlan, "strike_plan_t", "every striking decision"},
    {kStrokeResult, "stroke_result_t", "outcome of each robot stroke"},
    {kLoopStats, "loop_stats_t", "executive statistics per task"},
    {kControl, "control_command_t", "operator commands to ttbot-rt (start, stop, serve, shutdown, reset)"},
    {kFault, "fault_t", "the safety supervisor's faults: entered (what, which joint, value, limit) and cleared by RESET"},
    {kModelRacketTracker, "racket_tracker_model_t", "racket CRF tracker model pushed to ttbot-rt (ttbot model push)"},
    {kModelGp, "gp_target_model_t", "GP target predictor model pushed to ttbot-rt (ttbot model push gp)"},
    {kModelPolicy, "policy_model_t", "learned reaction policy pushed to ttbot-rt (ttbot model push policy)"},
    {kModelStriking, "striking_model_t", "striking-point database pushed to ttbot-rt (ttbot model push striking, ttbot striking learn)"},
    {kModelStatus, "model_status_t", "ttbot-rt's answer to each model message: accepted or refused, and why"},
};

}  // namespace ttbot::wire
