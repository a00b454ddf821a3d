#pragma once
// The robot's safety section of the config (`safety`): the supervisor's limits
// (control/safety_supervisor.h) and what a RESET does after a fault (robot/robot.h: Reset).

#include "common/serialize.h"
#include "control/safety_supervisor.h"

namespace ttbot::robot {

/// The safety supervisor (control/safety_supervisor.h) and what a RESET does after it.
struct RobotSafetyConfig {
  control::SafetyConfig supervisor;
  double recover_duration_s = 1.5;  ///< after a RESET: the move from where the arm stopped to the awaiting pose [s]

  template <class A> void Serialize(A* a) {
    supervisor.Serialize(a);
    a->Visit("recover_duration_s", &recover_duration_s, "after RESET: move back to the awaiting pose in this long [s]",
             common::Limits::Range(0.2, 10));
  }
};

}  // namespace ttbot::robot
