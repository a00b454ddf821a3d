#pragma once
// The robot's only ways to the outside world: interfaces a hardware driver can implement. ttbot-rt
// binds them to the simulator in-process (rt/sim_ports.h); a lab binds them to its WAM and cameras.
//
//   Clock               the time every stamp of the robot is in [s]
//   ArmPort             joint state in, motor torques out (the WAM's CAN bus: libbarrett's role)
//   BallCameraPort      the ball cameras' detections, frame set by frame set, hinted by the filter
//   OpponentCameraPort  the opponent cameras' frames (images), or racket pixels in a fast vision mode
//   BallStateSource     a ball state from outside perception (an external tracker; the simulator's
//                       truth-plus-noise sensing)
//   RacketPoseSource    the same for the opponent's racket
//   EvaluationTruth     simulator truth for evaluation-only policies (the oracle); hardware has none
//
// Threads: Clock, ArmPort, BallCameraPort, the sources and EvaluationTruth are called from the
// loop thread inside ticks and must not allocate or block (the realtime-safety test holds the
// simulator's bindings to that). OpponentCameraPort::Expose is called in the racket tick;
// OpponentCameraPort::Read on the racket tracker's own thread.

#include <Eigen/Core>
#include <opencv2/core.hpp>

#include "models/wam_dh_table.h"
#include "perception/ball_pipeline.h"
#include "prediction/ball_trajectory.h"

namespace ttbot::robot {

class Clock {
 public:
  virtual ~Clock() = default;
  /// Now [s].
  virtual double Now() const = 0;
};

/// The arm's measured joint state.
struct ArmMeasurement {
  models::JointVector q = models::JointVector::Zero();   ///< [rad]
  models::JointVector qd = models::JointVector::Zero();  ///< [rad/s]
};

class ArmPort {
 public:
  virtual ~ArmPort() = default;
  /// The latest joint state.
  virtual const ArmMeasurement& Read() = 0;
  /// Motor torques [N m], held until the next command.
  virtual void CommandTorque(const models::JointVector& tau) = 0;
};

/// The most ball candidates a port delivers per camera and frame set.
inline constexpr int kMaxBallCandidates = 8;

/// One frame set of the ball cameras: its exposure time and, per camera, the candidates found
/// (n < 0: that camera delivered no frame).
struct BallFrameSet {
  double t = 0.0;
  int n_cameras = 0;
  const perception::CameraCandidates* candidates = nullptr;  ///< n_cameras entries, valid until the next Take
};

class BallCameraPort {
 public:
  virtual ~BallCameraPort() = default;
  virtual int num_cameras() const = 0;
  /// The next frame set available at `now` (one exposed earlier, or at `now` for a port without
  /// latency); `wait`: block until it is (lock-step clock). False when none is.
  virtual bool Take(double now, bool wait, BallFrameSet* out) = 0;
  /// Triggers the frame set exposed at `now`; hints[c] (when hinted[c]) is where the ball should
  /// be in camera c, for a region-of-interest search.
  virtual void Expose(double now, const Eigen::Vector2d* hints, const bool* hinted) = 0;
};

/// What an opponent camera delivers: a colour image, or (fast vision mode) the racket-coloured
/// pixels already picked, as an 8-bit mask with its bounding window.
struct OpponentFrame {
  enum class Kind { kNone, kImage, kRacketPixels };
  Kind kind = Kind::kNone;  ///< kNone: no frame (dropped, dead camera)
  const cv::Mat* image = nullptr;  ///< kImage: BGR; kRacketPixels: the mask, full image size
  cv::Rect window;                 ///< kRacketPixels: where the mask's pixels are
};

class OpponentCameraPort {
 public:
  virtual ~OpponentCameraPort() = default;
  virtual int num_cameras() const = 0;
  /// Frames are colour images (else racket pixels, a fast vision mode).
  virtual bool delivers_images() const = 0;
  /// Triggers the frame set exposed at `t` (racket tick).
  virtual void Expose(double t) = 0;
  /// Camera c's frame of the last exposure (the tracker's thread); valid until the next Expose.
  virtual OpponentFrame Read(int camera) = 0;
};

/// A ball state estimated outside the robot's perception.
struct ExternalBallState {
  prediction::BallSample state;
  double position_sigma = 0.0, velocity_sigma = 0.0;  ///< per axis [m], [m/s]
  int flight_id = 0;                                   ///< the source's own count of flights
};

class BallStateSource {
 public:
  virtual ~BallStateSource() = default;
  /// The state at `now`; false while there is no ball.
  virtual bool Sense(double now, ExternalBallState* out) = 0;
};

/// An opponent racket pose estimated outside the robot's perception.
struct ExternalRacketPose {
  double t = 0.0;
  Eigen::Vector3d center = Eigen::Vector3d::Zero();
  Eigen::Vector3d normal = Eigen::Vector3d::UnitZ();
  Eigen::Vector3d velocity = Eigen::Vector3d::Zero();
};

class RacketPoseSource {
 public:
  virtual ~RacketPoseSource() = default;
  virtual bool Sense(double now, ExternalRacketPose* out) = 0;
};

/// Simulator truth, for policies that exist only to evaluate others (the oracle). A robot on
/// hardware has none; only rt/ binds it, and only when such a policy is configured.
class EvaluationTruth {
 public:
  virtual ~EvaluationTruth() = default;
  /// The true crossing of the hitting plane x = plane_x by the ball in flight, within horizon_s.
  virtual bool TruePlaneCrossing(double plane_x, double horizon_s, prediction::StrikingPoint* out) const = 0;
};

}  // namespace ttbot::robot
