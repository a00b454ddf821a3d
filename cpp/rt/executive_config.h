#pragma once
// Parameters of the realtime executive and of the wire.

#include <cstdint>
#include <string>

#include "common/serialize.h"
#include "rt/clock.h"

namespace ttbot::rt {

struct ExecutiveConfig {
  ClockMode clock = ClockMode::kRealtime;  ///< wall clock, or simulated in lock step
  double duration_s = 0.0;         ///< 0: run until stopped
  int64_t seed = 1;
  double physics_hz = 1000.0;
  double control_hz = 500.0;
  double ball_camera_hz = 200.0;
  double racket_camera_hz = 60.0;
  double stats_hz = 1.0;
  double spin_us = 300.0;     ///< busy wait before each control release (realtime clock), see rt/clock.h
  int rt_priority = 0;        ///< SCHED_FIFO priority of the loop thread; 0: normal scheduling
  bool lock_memory = true;    ///< mlockall() so that page faults never hit a tick (when allowed)
  int cpu = -1;               ///< pin the loop thread to this CPU, and move ttbot-rt's other threads off it; -1: no pinning
  /// Realtime clock: the control task runs on a thread of its own, one SCHED_FIFO priority above
  /// the loop's (when rt_priority > 0) and, with cpu set, alone on that CPU while the rest of the
  /// loop runs on the others. Ticks still take turns (rt/executive.h). Fast clock: no effect.
  bool control_thread = false;
  /// Realtime clock: the releases start at this offset into CLOCK_MONOTONIC's grid of control
  /// periods [us], so that another loop on the same CPU (the soak's bare loop, at another offset)
  /// never runs inside the control task's; -1: when the loop starts.
  double phase_us = -1.0;
  /// Fast clock: before each launcher serve the world waits (its clock stands still) until
  /// ttbot-rt has accepted a striking database pushed since the last stroke's result (before the
  /// first serve: any), i.e. the learner's answer to that stroke. rt/system.h.
  bool serve_hold = false;
  double serve_hold_timeout_s = 30.0;  ///< wall time a held serve (or stroke result) waits at most
  /// Fast clock: after each stroke's TT_STROKE_RESULT the world waits (its clock still) until
  /// ttbot-rt has accepted a policy pushed after it: the online LSTD-Q learner's answer, swapped in
  /// at that step, so that a run is deterministic given its seed. rt/system.h.
  bool result_hold = false;
  /// The simulated lab's operator: a safety fault (robot/robot.h) is RESET once the arm has been
  /// at rest this long (simulated time), as a person at the robot would after checking it; < 0:
  /// never (the fault holds until a RESET on TT_CONTROL, as on the real robot).
  double operator_reset_s = 1.0;

  template <class A> void Serialize(A* a) {
    using common::Limits;
    a->Visit("clock", &clock, "executive clock: realtime (wall) or fast (simulated, lock step)");
    a->Visit("duration_s", &duration_s, "run length [s]; 0 runs until stopped", Limits::AtLeast(0));
    a->Visit("seed", &seed, "seed of every random draw of the simulated world", Limits::AtLeast(0));
    a->Visit("physics_hz", &physics_hz, "world physics rate [Hz]", Limits::Range(1000, 20000));
    a->Visit("control_hz", &control_hz, "inverse-dynamics control rate [Hz]", Limits::Range(50, 5000));
    a->Visit("ball_camera_hz", &ball_camera_hz, "ball camera frame rate [Hz]", Limits::Range(1, 1000));
    a->Visit("racket_camera_hz", &racket_camera_hz, "opponent camera frame rate [Hz]", Limits::Range(1, 1000));
    a->Visit("stats_hz", &stats_hz, "TT_LOOP_STATS publication rate [Hz]", Limits::Range(0.01, 100));
    a->Visit("spin_us", &spin_us, "busy wait before each control-task release to hide wake-up latency [us] (realtime clock; the other tasks sleep to theirs)",
             Limits::Range(0, 5000));
    a->Visit("rt_priority", &rt_priority, "SCHED_FIFO priority of the loop thread, 0 = none (control_thread: the control thread's is one more)", Limits::Range(0, 98));
    a->Visit("lock_memory", &lock_memory, "lock the process memory (mlockall) when permitted");
    a->Visit("cpu", &cpu, "CPU to pin the loop thread to (ttbot-rt's other threads then run on the others), -1 = none", Limits::Range(-1, 1023));
    a->Visit("control_thread", &control_thread,
             "realtime clock: the control task on its own thread, one priority above the loop's, alone on executive.cpu if set");
    a->Visit("phase_us", &phase_us,
             "realtime clock: start the releases this far into CLOCK_MONOTONIC's grid of control periods [us]; -1 = when the loop starts",
             Limits::Range(-1, 1e6));
    a->Visit("serve_hold", &serve_hold,
             "fast clock: each launcher serve waits for a striking database pushed after every stroke (striking learn)");
    a->Visit("serve_hold_timeout_s", &serve_hold_timeout_s, "wall time a held serve or stroke result waits at most [s]",
             Limits::Range(0.01, 3600.0));
    a->Visit("result_hold", &result_hold,
             "fast clock: after each stroke result the world waits for a policy pushed after it (anticipation online)");
    a->Visit("operator_reset_s", &operator_reset_s,
             "simulated operator: RESET a safety fault after the arm has rested this long, < 0: never (sim time) [s]",
             Limits::Range(-1, 3600.0));
  }
};

struct LcmConfig {
  std::string url = "udpm://239.255.76.67:7667?ttl=0";  ///< ttl=0: never leaves the host
  int queue_capacity = 2048;

  template <class A> void Serialize(A* a) {
    using common::Limits;
    a->Visit("url", &url, "LCM provider URL (memq:// keeps everything in the process)");
    a->Visit("queue_capacity", &queue_capacity, "messages buffered between the loop and the wire",
             Limits::Range(16, 1 << 20));
  }
};

}  // namespace ttbot::rt
