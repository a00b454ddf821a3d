#pragma once
// ttbot-bench stage of the anticipation's target prediction: one GP target predictor query.

#include "app/bench_measure.h"

namespace ttbot::bench {

/// p99 goal of one query [us] (`ttbot bench` prints it beside the figures).
inline constexpr double kGpQueryP99GoalUs = 20.0;

Result BenchGpQuery(double seconds);

}  // namespace ttbot::bench
