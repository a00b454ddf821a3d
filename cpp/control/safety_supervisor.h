#pragma once
// The safety supervisor: every control tick, before the command goes to the arm, it checks the
// measured state, the reference and the command (in the spirit of libbarrett's safety module,
// which watches the WAM's limits every cycle and holds the arm in a fault state):
//
//   joint_position   q_j outside [lower_j − position_tolerance, upper_j + position_tolerance]
//                    (the plans keep 0.05 rad inside the limits, plan_checks.h; a measured joint
//                    past its limit means the tracking overshot into the joint stop)
//   joint_velocity   |q̇_j| > velocity_factor · velocity_limit_j (the planners' limit, PHYSICS.md:
//                    10 rad/s; infeasible plans are executed by design and the light wrist
//                    reaches 3x that in play, so the fault is for a runaway, not a fast stroke)
//   torque           |τ_j| of the command > torque_limit_j (1 + torque_tolerance): the
//                    controller clamps, so this catches a command that bypassed the clamp
//   arm_over_table,  a link or racket point of the measured configuration inside the table's
//   racket_over_table keep-out volume (kinematics/table_clearance.h) with the supervisor's own,
//                    smaller clearances than the plans'
//   loop_overrun     this tick came more than overrun_periods control periods after the last
//   stale_ball       a stroke is running (the hitting movement, before the hit) and the newest
//                    ball state is older than ball_stale_s
//   non_finite       NaN or Inf in the measured state, the reference or the command
//
// On the first violation it latches a fault (what, which joint or point, value, limit) and from
// then on gives the stop reference: the arm brought to rest by the controller's damping (q_des =
// the measured q, q̇_des = q̈_des = 0, so a = −K_d q̇ with gravity compensated by the inverse
// dynamics, and the command clamped to the torque limits), then held where it came to rest
// (|q̇_j| < rest_speed for every joint). The fault stays until Reset(). Allocation-free.
//
// Recovery: an arm that came to rest past a joint limit (a push can leave it there) or inside the
// table's keep-out volume would fault again on the first tick after a reset. So after Reset() a
// joint already past its limit may only move back: its bound is where it rested (plus the
// tolerance) until it is inside its range again; and the clearance check waits until the arm has
// left the keep-out volume once (the recovery move to the awaiting pose leads out of it).

#include <array>
#include <cstdint>

#include "common/serialize.h"
#include "kinematics/table_clearance.h"
#include "kinematics/wam_dh.h"
#include "models/racket_geometry.h"
#include "models/table.h"
#include "models/wam_config.h"

namespace ttbot::control {

using kinematics::JointVector;

/// Values match ttbot_msgs::fault_t::FAULT_*.
enum class SafetyFault : int8_t {
  kNone = 0,
  kJointPosition = 1,
  kJointVelocity = 2,
  kTorque = 3,
  kArmOverTable = 4,
  kRacketOverTable = 5,
  kLoopOverrun = 6,
  kStaleBall = 7,
  kNonFinite = 8,
};
/// Static name, e.g. "joint_velocity" ("" for kNone).
const char* SafetyFaultName(SafetyFault f);

struct SafetyConfig {
  bool enabled = true;
  double position_tolerance = 0.02;  ///< past the joint limits (the soft joint stop gives a little) [rad]
  double velocity_factor = 4.0;      ///< of WamConfig::velocity_limit [1]
  double torque_tolerance = 1e-6;    ///< relative, past WamConfig::torque_limit [1]
  double link_clearance = 0.03;      ///< arm points above the table surface [m]
  double racket_clearance = 0.0;     ///< racket disc above the table surface [m]
  double footprint_margin = 0.0;     ///< added to the table footprint [m]
  int overrun_periods = 5;           ///< a tick this many control periods late [1]
  double ball_stale_s = 0.1;         ///< while a stroke runs [s]
  double rest_speed = 0.05;          ///< every |q̇_j| below this: at rest [rad/s]

  template <class A> void Serialize(A* a) {
    using common::Limits;
    a->Visit("enabled", &enabled, "watch the limits every control tick and stop the arm on a violation");
    a->Visit("position_tolerance", &position_tolerance, "joint position fault this far past a joint limit [rad]",
             Limits::Range(0, 0.5));
    a->Visit("velocity_factor", &velocity_factor, "joint velocity fault above this multiple of wam.velocity_limit",
             Limits::Range(1, 20));
    a->Visit("torque_tolerance", &torque_tolerance, "torque fault this far (relative) past wam.torque_limit",
             Limits::Range(0, 1));
    a->Visit("link_clearance", &link_clearance, "arm points at least this far above the table surface [m]",
             Limits::Range(0, 0.5));
    a->Visit("racket_clearance", &racket_clearance, "racket disc at least this far above the table surface [m]",
             Limits::Range(0, 0.5));
    a->Visit("footprint_margin", &footprint_margin, "added to the table footprint on every side [m]",
             Limits::Range(0, 0.5));
    a->Visit("overrun_periods", &overrun_periods, "loop overrun fault when a control tick is this many periods late",
             Limits::Range(2, 1000));
    a->Visit("ball_stale_s", &ball_stale_s, "stale ball fault: no ball state for this long while a stroke runs [s]",
             Limits::Range(0.005, 10));
    a->Visit("rest_speed", &rest_speed, "the arm is at rest when every joint is slower than this [rad/s]",
             Limits::Range(1e-4, 1));
  }
};

struct SafetyVerdict {
  SafetyFault fault = SafetyFault::kNone;
  int index = -1;      ///< joint 0..6, link 1..7 or racket point 0..8; −1 when none applies
  double value = 0.0;  ///< the offending value (rad, rad/s, N m, m, s)
  double limit = 0.0;  ///< the limit it broke
  double t = 0.0;      ///< when [s]
};

/// One control tick's inputs (the command is the one about to be sent).
struct SafetyTick {
  double t = 0.0;
  const JointVector* q = nullptr;
  const JointVector* qd = nullptr;
  const JointVector* q_des = nullptr;
  const JointVector* qd_des = nullptr;
  const JointVector* qdd_des = nullptr;
  const JointVector* torque = nullptr;
  bool stroke_running = false;  ///< the hitting movement, before the hit
  double ball_age = 0.0;        ///< now − exposure of the newest ball state [s] (∞: none)
};

class SafetySupervisor {
 public:
  /// `period`: the control task's period [s]. Throws std::invalid_argument on a bad config.
  SafetySupervisor(const SafetyConfig& config, const models::WamConfig& wam, const models::TableConfig& table,
                   const models::RacketGeometry& racket, double period);

  /// Checks one tick. Returns true while the supervisor is in its fault state (just entered or
  /// latched). Allocation-free.
  bool Check(const SafetyTick& tick);

  /// The reference while faulted: damp to rest, then hold. `q`, `qd` are the measured state
  /// (non-finite values are replaced by the last finite ones).
  void StopReference(const JointVector& q, const JointVector& qd, JointVector* q_des, JointVector* qd_des,
                     JointVector* qdd_des);

  /// Leaves the fault state (a RESET command). False (and still faulted) while the arm is not at rest.
  bool Reset(double t);

  bool faulted() const { return faulted_; }
  /// The last finite measured state (what the stop uses when a measurement is not finite).
  const JointVector& last_finite_q() const { return last_q_; }
  const JointVector& last_finite_qd() const { return last_qd_; }
  bool at_rest() const { return at_rest_; }
  /// The fault that was latched (valid while faulted, and after a reset until the next one).
  const SafetyVerdict& fault() const { return fault_; }
  int64_t faults() const { return faults_; }
  const SafetyConfig& config() const { return config_; }

 private:
  SafetyVerdict FirstViolation(const SafetyTick& tick);

  SafetyConfig config_;
  models::WamConfig wam_;
  models::TableConfig table_;
  models::RacketGeometry racket_;
  kinematics::TableClearance clearance_;
  Eigen::Isometry3d base_, tool_;
  double period_;
  JointVector lower_, upper_;  // the position bounds in force (widened for a recovery)
  bool clearance_waived_ = false;  // after a reset inside the keep-out volume, until out of it
  bool have_last_t_ = false;
  double last_t_ = 0.0;
  bool faulted_ = false;
  bool at_rest_ = false;
  bool holding_ = false;
  JointVector hold_q_ = JointVector::Zero();
  JointVector last_q_ = JointVector::Zero(), last_qd_ = JointVector::Zero();
  SafetyVerdict fault_;
  int64_t faults_ = 0;
  kinematics::WamFrames frames_;
};

}  // namespace ttbot::control
