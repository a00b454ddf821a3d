// ttbot-bare-loop: the realtime executive with one task that does nothing, for comparison with
// ttbot-rt's control task on the same machine at the same time (`ttbot soak --realtime`).
//
//   ttbot-bare-loop --seconds S [--rate-hz HZ] [--spin-us US] [--rt-priority N] [--cpu C]
//                   [--phase-us US] [--wake-hz HZ] [--handoff-hz HZ] [--no-lock-memory] [--json PATH]
//
// The loop is rt::Executive itself on the realtime clock (absolute releases, clock_nanosleep to
// spin_us before each, then a busy wait: rt/clock.h), so its period errors and missed deadlines
// are counted exactly as ttbot-rt counts the control task's (rt/executive.cc, rt/period_stats.h):
// a tick ending after the next release is missed, and after an overrun of more than a period the
// releases already past are skipped and counted missed. It takes ttbot-rt's scheduling as
// rt/scheduling.h applies it to both: mlockall when permitted, SCHED_FIFO N when N > 0. What the host does
// to a waking thread shows here; what the control task shows beyond it is the loop's own.
// --phase-us puts its releases that far into CLOCK_MONOTONIC's grid of periods (rt/clock.h): on
// one CPU with ttbot-rt (executive.phase_us 0) at half a period, its busy wait never falls inside
// the control task's tick.
// --wake-hz and --handoff-hz give the loop ttbot-rt's shape without its work, to tell the two
// apart: a second empty task that sleeps to its own releases (as the world's physics, 1 kHz, does:
// one more wake-up of the thread per release), and an empty job handed to a worker thread through
// common::AsyncStage (as the cameras do at 200 and 60 Hz: a FUTEX_WAKE, and so an inter-processor
// interrupt to the worker's CPU, per hand-off). The worker runs on the other CPUs (--cpu).
//
// Exit codes: 0 success, 2 bad command line, 1 runtime failure.

#include <sched.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <memory>
#include <string>

#include "common/async_stage.h"
#include "common/atomic_file.h"
#include "rt/executive.h"
#include "rt/executive_config.h"
#include "rt/scheduling.h"

namespace {

[[noreturn]] void Usage(const std::string& why) {
  std::fprintf(stderr,
               "ttbot-bare-loop: %s\n"
               "usage: ttbot-bare-loop --seconds S [--rate-hz HZ] [--spin-us US] [--rt-priority N] [--cpu C] "
               "[--phase-us US] [--wake-hz HZ] [--handoff-hz HZ] [--no-lock-memory] [--json PATH]\n",
               why.c_str());
  std::exit(2);
}

double ParseNumber(const std::string& flag, const char* text, double lo, double hi) {
  char* end = nullptr;
  const double v = std::strtod(text, &end);
  if (end == text || *end != '\0' || !std::isfinite(v) || v < lo || v > hi)
    Usage(flag + " expects a number in [" + std::to_string(lo) + ", " + std::to_string(hi) + "], got '" + text + "'");
  return v;
}

struct Options {
  double seconds = 0.0;
  double rate_hz = ttbot::rt::ExecutiveConfig{}.control_hz;
  double spin_us = ttbot::rt::ExecutiveConfig{}.spin_us;
  int rt_priority = 0;
  int cpu = -1;  // pinned to this CPU; -1: not pinned
  double phase_us = -1;  // releases this far into CLOCK_MONOTONIC's grid of periods; -1: from the start
  double wake_hz = 0;     // > 0: a second empty task at this rate that sleeps to its releases
  double handoff_hz = 0;  // > 0: an empty job handed to a worker thread at this rate
  bool lock_memory = true;
  std::string json;
};

Options Parse(int argc, char** argv) {
  Options o;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    auto value = [&]() -> const char* {
      if (i + 1 >= argc) Usage(a + " needs a value");
      return argv[++i];
    };
    if (a == "--seconds") {
      o.seconds = ParseNumber(a, value(), 1e-3, 1e6);
    } else if (a == "--rate-hz") {
      o.rate_hz = ParseNumber(a, value(), 1, 1e5);
    } else if (a == "--spin-us") {
      o.spin_us = ParseNumber(a, value(), 0, 5000);
    } else if (a == "--rt-priority") {
      o.rt_priority = static_cast<int>(ParseNumber(a, value(), 0, 99));
    } else if (a == "--cpu") {
      o.cpu = static_cast<int>(ParseNumber(a, value(), 0, 4095));
    } else if (a == "--phase-us") {
      o.phase_us = ParseNumber(a, value(), 0, 1e6);
    } else if (a == "--wake-hz") {
      o.wake_hz = ParseNumber(a, value(), 1, 1e5);
    } else if (a == "--handoff-hz") {
      o.handoff_hz = ParseNumber(a, value(), 1, 1e5);
    } else if (a == "--no-lock-memory") {
      o.lock_memory = false;
    } else if (a == "--json") {
      o.json = value();
    } else {
      Usage("unknown argument '" + a + "'");
    }
  }
  if (o.seconds <= 0) Usage("--seconds is required");
  return o;
}

std::string PolicyName() {
  const int p = sched_getscheduler(0);
  sched_param param{};
  sched_getparam(0, &param);
  if (p == SCHED_FIFO) return "SCHED_FIFO " + std::to_string(param.sched_priority);
  if (p == SCHED_RR) return "SCHED_RR " + std::to_string(param.sched_priority);
  return p == SCHED_OTHER ? "SCHED_OTHER" : "policy " + std::to_string(p);
}

}  // namespace

int main(int argc, char** argv) {
  const Options o = Parse(argc, argv);
  // The worker starts before the loop takes its scheduling, as ttbot-rt's do (normal scheduling).
  std::unique_ptr<ttbot::common::AsyncStage> stage;
  if (o.handoff_hz > 0) stage = std::make_unique<ttbot::common::AsyncStage>("handoff", [] {});
  const bool locked = ttbot::rt::ApplySchedulingPolicy("ttbot-bare-loop", o.lock_memory, o.rt_priority, o.cpu);
  if (stage && o.cpu >= 0) ttbot::rt::MoveOtherThreadsOff("ttbot-bare-loop", o.cpu);
  try {
    ttbot::rt::Executive exec(ttbot::rt::ClockMode::kRealtime, static_cast<int64_t>(std::llround(o.spin_us * 1e3)));
    exec.AddTask("bare", o.rate_hz, [](const ttbot::rt::Tick&) {});
    if (o.wake_hz > 0) exec.AddTask("wake", o.wake_hz, [](const ttbot::rt::Tick&) {}, /*catch_up=*/true, /*spin=*/false);
    if (stage)
      exec.AddTask("handoff", o.handoff_hz, [&stage](const ttbot::rt::Tick&) {
        stage->Collect(false);
        stage->Submit();
      }, /*catch_up=*/false, /*spin=*/false);
    if (o.phase_us >= 0) exec.SetPhase(std::llround(1e9 / o.rate_hz), std::llround(o.phase_us * 1e3));
    exec.Run(o.seconds, nullptr);
    const ttbot::rt::PeriodStats& s = exec.task_stats(0);
    char buf[1024];
    std::snprintf(buf, sizeof(buf),
                  "{\"rate_hz\": %.6g, \"cpu\": %d, \"seconds\": %.6g, \"wall_s\": %.6f, \"spin_us\": %.6g, \"scheduling\": \"%s\", "
                  "\"mlockall\": %s, \"wake_hz\": %.6g, \"handoff_hz\": %.6g, \"ticks\": %lld, \"missed\": %lld, \"period_error_mean_ms\": %.6f, "
                  "\"period_error_p50_ms\": %.6f, \"period_error_p99_ms\": %.6f, \"period_error_p999_ms\": %.6f, "
                  "\"period_error_max_ms\": %.6f, \"exec_time_max_ms\": %.6f, \"missed_events_monotonic_s\": [",
                  o.rate_hz, o.cpu, o.seconds, exec.wall_s(), o.spin_us, PolicyName().c_str(), locked ? "true" : "false", o.wake_hz, o.handoff_hz,
                  static_cast<long long>(s.ticks()), static_cast<long long>(s.missed()), s.lateness_mean_ms(),
                  s.lateness_quantile_ms(0.5), s.lateness_quantile_ms(0.99), s.lateness_quantile_ms(0.999),
                  s.lateness_max_ms(), s.exec_max_ms());
    std::string json = buf;
    // When each miss was found (CLOCK_MONOTONIC, as ttbot-rt's summary gives them): [time, count].
    for (std::size_t i = 0; i < s.miss_events().size(); ++i) {
      const auto& e = s.miss_events()[i];
      std::snprintf(buf, sizeof(buf), "%s[%.9f, %lld]", i ? ", " : "", e.monotonic_ns * 1e-9,
                    static_cast<long long>(e.count));
      json += buf;
    }
    // Beside each: its start lateness [ms] (the bare loop has no other task to queue behind).
    json += "], \"missed_events_lateness_ms\": [";
    for (std::size_t i = 0; i < s.miss_events().size(); ++i) {
      std::snprintf(buf, sizeof(buf), "%s%.6f", i ? ", " : "", s.miss_events()[i].cause.lateness_ns * 1e-6);
      json += buf;
    }
    json += "]}\n";
    std::fputs(json.c_str(), stdout);
    if (!o.json.empty()) ttbot::common::WriteFileAtomically(o.json, json);  // throws naming the path
  } catch (const std::exception& e) {
    std::fprintf(stderr, "ttbot-bare-loop: %s\n", e.what());
    return 1;
  }
  return 0;
}
