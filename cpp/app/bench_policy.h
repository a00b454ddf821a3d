#pragma once
// ttbot-bench stage of the anticipation's reaction policy: one decision step of the learned
// policy (decision/lspi_policy.h).

#include "app/bench_measure.h"

namespace ttbot::bench {

/// p99 goal of one step [us] (`ttbot bench` prints it beside the figures).
inline constexpr double kPolicyStepP99GoalUs = 10.0;

Result BenchPolicyStep(double seconds);

}  // namespace ttbot::bench
