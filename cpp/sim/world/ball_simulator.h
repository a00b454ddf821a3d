#pragma once
// Truth simulation of the ball: free flight (ball_flight.h) with continuous (swept) contact
// against the table top, the net, the floor and up to kMaxRackets moving racket discs, each
// contact resolved by the impulse model of ball_contact.h.
//
// Geometry (world frame, from TableConfig and RacketGeometry):
//   table top  box x ∈ ±length/2, y ∈ ±width/2, z ∈ [height − thickness, height]
//   net        box x ∈ ±net_thickness/2, |y| ≤ net_half_width(), z ∈ [height, net_top()]
//   floor      half-space z ≤ 0
//   racket     solid disc (cylinder) of radius `radius` and half thickness `half_thickness`,
//              centre c and orientation q (racket → world, disc normal = local +z).
// Each object has an exact signed distance d(p) from the ball's surface (centre distance − r).
//
// One Step(dt), in pseudocode:
//   t = 0
//   repeat (at most kMaxPasses):
//     end = RK4(state, dt − t); path = cubic Hermite through (state, end)
//     for each object: conservative advancement τ ← τ + d(path(τ), t + τ) / L on [0, dt − t],
//       L ≥ ball speed + speed of any point of the object (so d never jumps past 0), until
//       d ≤ kHitTolerance (time of impact) or τ leaves the interval (no contact)
//     none hit → state = end, done
//     earliest τ* → state = RK4(state, τ*) (re-integrated, not interpolated); apply the contact
//       impulse with that object's restitution/friction; record a ContactEvent; t += τ*
//   objects the ball rests on (d ≤ kSkin and approaching slower than kRestingSpeed) are left
//   out of the sweep and, at the end of the step, the ball is projected out of them with its
//   inward normal velocity removed (resting contact; impacts below kRestingSpeed are inelastic,
//   which ends the infinite sequence of ever smaller bounces).
// Racket poses inside the step are interpolated: centre linearly, orientation by slerp, between
// (center0, orient0) at t = 0 and (center1, orient1) at t = dt; `velocity` and
// `angular_velocity` are the racket's rigid-body velocity used by the contact impulse (pass
// the ones consistent with the poses). Nothing allocates; a free-flight step costs one RK4 step
// plus one distance per object.

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <cstdint>

#include "models/ball_model.h"
#include "models/racket_geometry.h"
#include "models/table.h"
#include "sim/shared_models.h"

namespace ttbot::sim {

/// One racket's motion over a step, world frame.
struct RacketMotion {
  Eigen::Vector3d center0 = Eigen::Vector3d::Zero();  ///< disc centre at the step's start [m]
  Eigen::Vector3d center1 = Eigen::Vector3d::Zero();  ///< disc centre at the step's end [m]
  Eigen::Quaterniond orient0 = Eigen::Quaterniond::Identity();  ///< racket → world at start
  Eigen::Quaterniond orient1 = Eigen::Quaterniond::Identity();  ///< racket → world at end
  Eigen::Vector3d velocity = Eigen::Vector3d::Zero();  ///< of the centre, for the impulse [m/s]
  Eigen::Vector3d angular_velocity = Eigen::Vector3d::Zero();  ///< world frame [rad/s]
  int id = 0;  ///< caller's name for the racket, copied into ContactEvent::racket_id
};

struct ContactEvent {
  enum Kind { kTable = 0, kNet = 1, kFloor = 2, kRacket = 3 };
  Kind kind = kTable;
  int racket_id = -1;          ///< RacketMotion::id for kRacket, else −1
  double time_in_step = 0;     ///< [s] from the start of the step
  Eigen::Vector3d pos = Eigen::Vector3d::Zero();     ///< ball centre at impact [m]
  Eigen::Vector3d normal = Eigen::Vector3d::Zero();  ///< surface normal towards the ball
  double normal_speed_in = 0;  ///< approach speed relative to the surface [m/s], > 0
  double normal_speed_out = 0; ///< separation speed relative to the surface [m/s]
  bool sliding = false;        ///< Nakashima's sliding case (else rolling)
};

class BallSimulator {
 public:
  static constexpr int kMaxRackets = 4;
  static constexpr int kMaxPasses = 16;        ///< sweeps (contacts or splits) per step
  static constexpr int kMaxAdvance = 256;      ///< conservative-advancement iterations per sweep
  static constexpr double kHitTolerance = 1e-7;  ///< [m] distance accepted as touching
  static constexpr double kSkin = 1e-5;          ///< [m] "in contact" for the resting test
  static constexpr double kRestingSpeed = 0.05;  ///< [m/s] slower impacts are inelastic

  BallSimulator(const TableConfig& table, const RacketGeometry& racket);

  void SetCoefficients(const BallCoefficients& c) { coeffs_ = c; }
  const BallCoefficients& coefficients() const { return coeffs_; }
  void Reset(const BallState& s) { state_ = s; }
  const BallState& state() const { return state_; }

  /// Advances the ball by dt > 0 [s]. `rackets` holds n_rackets ≤ kMaxRackets motions over this
  /// step (may be null when n_rackets = 0). Writes up to max_events contacts, in time order,
  /// into `events` and returns how many it wrote (further contacts still happen; they are
  /// counted in dropped_events()).
  int Step(double dt, const RacketMotion* rackets, int n_rackets, ContactEvent* events,
           int max_events);

  /// Signed distance [m] of the ball's surface from the table, net or floor (kind) for a ball
  /// centre at `pos`; the unit normal of the closest feature goes to `normal`.
  double StaticDistance(ContactEvent::Kind kind, const Eigen::Vector3d& pos,
                        Eigen::Vector3d* normal) const;

  /// Steps in which the ball was found more than 1 mm inside an object and projected out
  /// (counted, not thrown; should stay 0).
  int64_t deep_penetrations() const { return deep_penetrations_; }
  int64_t dropped_events() const { return dropped_events_; }

 private:
  struct Path;
  struct RacketStep {
    Eigen::Vector3d c0, dc;
    Eigen::Quaterniond q0, q1;
    double speed_bound;
  };
  static constexpr int kNumStatic = 3;  // table, net, floor; rackets follow

  double Distance(int obj, const Eigen::Vector3d& pos, double t, Eigen::Vector3d* normal,
                  Eigen::Vector3d* surface_velocity) const;
  void RacketPose(int i, double t, Eigen::Vector3d* c, Eigen::Quaterniond* q) const;
  void ProjectOut(double t);

  TableConfig table_;
  RacketGeometry racket_;
  BallCoefficients coeffs_;
  BallState state_;
  Eigen::Vector3d table_lo_, table_hi_, net_lo_, net_hi_;
  // Per-step scratch (no allocation).
  const RacketMotion* rackets_ = nullptr;
  int n_rackets_ = 0;
  double dt_ = 0;
  RacketStep racket_steps_[kMaxRackets];
  int64_t deep_penetrations_ = 0;
  int64_t dropped_events_ = 0;
};

}  // namespace ttbot::sim
