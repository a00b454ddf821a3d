#pragma once
// When the opponent's swing starts, as perception sees it: the perceived racket speed rising
// above start_speed after it rested below rest_speed for rest_frames racket frames. The start
// time is the first frame above start_speed. A later rest-then-rise moves the start to the later
// swing (the latest swing before the ball comes is the one that hits it).
//
// The opponent's backswing (a quintic of ~0.3 m over 0.3 s, sim/world/opponent_config.h) passes
// 0.5 m/s about 40 ms after it starts; its ready pose rests within a few cm/s, plus the velocity
// filter's noise. Allocation-free.

#include "common/serialize.h"

namespace ttbot::perception {

struct SwingDetectorConfig {
  double start_speed = 0.5;  ///< [m/s]
  double rest_speed = 0.25;  ///< [m/s]
  int rest_frames = 3;

  template <class A> void Serialize(A* a) {
    using common::Limits;
    a->Visit("start_speed", &start_speed, "racket speed at which a swing starts [m/s]", Limits::Range(0.05, 20));
    a->Visit("rest_speed", &rest_speed, "racket speed below which it rests [m/s]", Limits::Range(0.0, 20));
    a->Visit("rest_frames", &rest_frames, "racket frames at rest before a swing can start", Limits::Range(1, 1000));
  }
};

class SwingDetector {
 public:
  explicit SwingDetector(const SwingDetectorConfig& c = {}) : c_(c) {}

  /// One racket frame at t with the perceived racket speed. Returns true when a swing starts here.
  bool Update(double t, double speed) {
    if (speed < c_.rest_speed) {
      ++rest_;
      return false;
    }
    const bool start = speed >= c_.start_speed && rest_ >= c_.rest_frames;
    if (speed >= c_.start_speed) rest_ = 0;
    if (start) {
      start_t_ = t;
      seen_ = true;
    }
    return start;
  }
  /// The frame has no racket estimate: neither rest nor motion.
  void Miss() {}

  double start_t() const { return start_t_; }
  /// Whether a swing start was seen at all (start_t() is then the latest one).
  bool has_start() const { return seen_; }

 private:
  SwingDetectorConfig c_;
  int rest_ = 0;
  double start_t_ = 0.0;
  bool seen_ = false;
};

}  // namespace ttbot::perception
