#pragma once
// ttbot-bench stage of the striking-point paper's selector (prediction/learned_striking_selector.h):
// one Select over |H| = 256 candidates with a full database of U_N = 100 entries.

#include "app/bench_measure.h"

namespace ttbot::bench {

/// p99 goal of one selection [us] (issue 12).
inline constexpr double kStrikingSelectP99GoalUs = 50.0;

Result BenchStrikingSelect(double seconds);

}  // namespace ttbot::bench
