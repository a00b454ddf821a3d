#pragma once
// The robot's ports (robot/ports.h) bound to the simulated world, in-process. Each reads the
// world's truth only to produce what the real device would deliver (a joint state, camera frames,
// detections); the robot never sees the World itself.
//
//   SimClock             the world's time
//   SimArm               the MuJoCo arm's joint state; torques to its motors
//   SimProjectedBallCameras  the ball cameras' fast vision mode: the true ball projected to
//                        pixels with noise, misses and false blobs (sim/imaging/projected_ball_camera.h),
//                        exposed at the tick itself (no latency)
//   SimBallCameraImages  (rt/ball_camera_frames.h) rendered images and the detector, one frame late
//   SimOpponentCameras   rendered opponent-camera images, or (fast vision mode) the projected
//                        blade's racket pixels (sim/imaging/racket_disc_mask.h)
//   SimSensing           truth plus Gaussian noise for the ball state and the opponent's racket
//                        (perception switched off: sensing.*); one RNG stream for both, in tick order
//   SimTruth             the true hitting-plane crossing, for the oracle policy (evaluation only)

#include <memory>
#include <vector>

#include "common/random.h"
#include "perception/camera_model.h"
#include "robot/ports.h"
#include "rt/ball_camera_frames.h"
#include "rt/racket_perception_config.h"
#include "rt/system_config.h"
#include "sim/imaging/camera_faults.h"
#include "sim/imaging/opponent_camera_renderer.h"
#include "sim/imaging/projected_ball_camera.h"
#include "sim/opponent/rally_referee.h"
#include "sim/world/world.h"

namespace ttbot::rt {

class SimClock final : public robot::Clock {
 public:
  explicit SimClock(const sim::World* world) : world_(world) {}
  double Now() const override { return world_->time(); }

 private:
  const sim::World* world_;
};

class SimArm final : public robot::ArmPort {
 public:
  explicit SimArm(sim::World* world) : world_(world) {}
  const robot::ArmMeasurement& Read() override;
  void CommandTorque(const models::JointVector& tau) override { world_->SetArmTorque(tau); }

 private:
  sim::World* world_;
  robot::ArmMeasurement m_;
};

class SimProjectedBallCameras final : public robot::BallCameraPort {
 public:
  SimProjectedBallCameras(const sim::World* world, const std::vector<models::CameraConfig>& rig,
                          const PerceptionConfig& config, double ball_radius, uint64_t seed,
                          const sim::CameraFaultsConfig& faults = {});
  int num_cameras() const override { return static_cast<int>(cameras_.size()); }
  bool Take(double now, bool wait, robot::BallFrameSet* out) override;
  void Expose(double, const Eigen::Vector2d*, const bool*) override {}

 private:
  const sim::World* world_;
  std::vector<std::unique_ptr<sim::ProjectedBallCamera>> cameras_;
  std::vector<std::array<perception::BallDetection, robot::kMaxBallCandidates>> detections_;
  std::vector<perception::CameraCandidates> candidates_;
};

class SimBallCameraImages final : public robot::BallCameraPort {
 public:
  SimBallCameraImages(const sim::World* world, const std::vector<models::CameraConfig>& rig,
                      const PerceptionConfig& config, const sim::WorldConfig& wc, uint64_t seed,
                      const sim::CameraFaultsConfig& faults = {});
  int num_cameras() const override { return frames_.n_cameras(); }
  bool Take(double now, bool wait, robot::BallFrameSet* out) override;
  void Expose(double now, const Eigen::Vector2d* hints, const bool* hinted) override;
  int64_t late() const { return frames_.late(); }

 private:
  const sim::World* world_;
  BallCameraFrames frames_;
};

class SimOpponentCameras final : public robot::OpponentCameraPort {
 public:
  SimOpponentCameras(const sim::World* world, const std::vector<models::CameraConfig>& rig,
                     const RacketPerceptionConfig& config, const sim::WorldConfig& wc, uint64_t seed,
                     const sim::CameraFaultsConfig& faults = {});
  int num_cameras() const override { return static_cast<int>(cameras_.size()); }
  bool delivers_images() const override { return !renderers_.empty(); }
  void Expose(double t) override;
  robot::OpponentFrame Read(int camera) override;
  /// Without a world (world = null: scripted scenes in tests and tools), the racket and ball the
  /// next Expose shows.
  void SetScene(const sim::RacketState& racket, const Eigen::Vector3d& ball, bool ball_present);

 private:
  const sim::World* world_;
  RacketPerceptionConfig config_;
  models::RacketGeometry racket_;
  std::vector<perception::CameraModel> cameras_;  // the true cameras
  std::vector<std::unique_ptr<sim::OpponentCameraRenderer>> renderers_;  // images
  common::Rng rng_;                                                     // racket pixels
  std::vector<sim::CameraFaultPlan> faults_;
  std::vector<cv::Mat> masks_;
  // The exposure (copied in the tick, read by the tracker's thread).
  double t_ = 0.0;
  sim::RacketState racket_state_;
  Eigen::Vector3d ball_ = Eigen::Vector3d::Zero();
  bool ball_present_ = false;
  sim::OpponentFigure figure_;
};

class SimSensing final : public robot::BallStateSource, public robot::RacketPoseSource {
 public:
  /// Flights are counted as the referee counts new balls (rallies), else as the world's serves.
  SimSensing(const sim::World* world, const sim::RallyReferee* referee, const SensingConfig& config, uint64_t seed)
      : world_(world), referee_(referee), config_(config), rng_(seed) {}
  bool Sense(double now, robot::ExternalBallState* out) override;
  bool Sense(double now, robot::ExternalRacketPose* out) override;

 private:
  const sim::World* world_;
  const sim::RallyReferee* referee_;
  SensingConfig config_;
  common::Rng rng_;
};

class SimTruth final : public robot::EvaluationTruth {
 public:
  explicit SimTruth(const sim::World* world) : world_(world) {}
  bool TruePlaneCrossing(double plane_x, double horizon_s, prediction::StrikingPoint* out) const override {
    return world_->TruthPlaneCrossing(plane_x, horizon_s, &out->t, &out->pos, &out->vel);
  }

 private:
  const sim::World* world_;
};

}  // namespace ttbot::rt
