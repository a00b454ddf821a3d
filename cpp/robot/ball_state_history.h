#pragma once
// The robot's recent ball states, as it published them on TT_BALL_STATE (their utimes), so that a
// racket frame is paired with the ball state exposed at or before it — the pairing the training
// samples were made with (python/ttbot/dataset/extract.py: the latest TT_BALL_STATE whose utime
// <= the racket sample's utime), not merely the latest state known when the frame is processed
// (a racket frame is collected one racket tick after its exposure). A fixed ring: no allocation.

#include <array>
#include <cstdint>

#include <Eigen/Core>

namespace ttbot::robot {

class BallStateHistory {
 public:
  /// 320 ms of 200 Hz states: far more than a racket frame's age when it is processed.
  static constexpr int kCapacity = 64;

  struct Entry {
    int64_t utime = -1;
    Eigen::Vector3d pos = Eigen::Vector3d::Zero(), vel = Eigen::Vector3d::Zero();
  };

  /// A state just published (in publication order).
  void Add(int64_t utime, const Eigen::Vector3d& pos, const Eigen::Vector3d& vel) {
    head_ = (head_ + 1) % kCapacity;
    ring_[head_] = {utime, pos, vel};
    if (size_ < kCapacity) ++size_;
  }

  /// The latest state kept with utime <= `utime` (of equal utimes the one added last); false if none.
  bool LatestAtOrBefore(int64_t utime, Entry* out) const {
    for (int k = 0; k < size_; ++k) {
      const Entry& e = ring_[(head_ - k + kCapacity) % kCapacity];
      if (e.utime <= utime) {
        *out = e;
        return true;
      }
    }
    return false;
  }

  int size() const { return size_; }

 private:
  std::array<Entry, kCapacity> ring_{};
  int head_ = kCapacity - 1;
  int size_ = 0;
};

}  // namespace ttbot::robot
