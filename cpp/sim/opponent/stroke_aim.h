#pragma once
// How the opponent must strike to send the ball to a target on the robot's virtual hitting plane.
//
// Unknown: the ball's velocity v_out just after the contact at p (3). Conditions (3): under the
// nominal flight model (prediction::FlightPredictor: drag, Magnus with the spin the contact
// gives, the table bounce) the ball bounces once on the robot's half at x = x_b and then
// crosses the robot's plane x = x_h at (y_t, z_t):
//   r(v_out) = [crossing.y − y_t,  crossing.z − z_t,  bounce.x − x_b] = 0.
// Newton on r with a forward-difference Jacobian (three more predictions per step), started
// from the drag-free shot to the bounce point and halved while a step leaves the set of valid
// flights (net, no bounce, no crossing). The spin after the contact comes from the contact
// inversion (planning::RacketHittingState::InvertContact) at every step, so the flight and
// the racket agree. Then the racket: normal n and velocity s n (the world's contact model
// inverted), blade centre p − (r_ball + half_thickness) n.
//
// World frame, SI units; allocation-free after construction (~50 us per Newton step; the
// predictions use 4 ms RK4 steps).

#include <Eigen/Core>
#include <memory>

#include "planning/racket_hitting_state.h"
#include "prediction/flight_predictor.h"

namespace ttbot::sim {

struct AimResult {
  bool ok = false;
  Eigen::Vector3d ball_velocity = Eigen::Vector3d::Zero();   ///< v_out [m/s]
  Eigen::Vector3d ball_spin = Eigen::Vector3d::Zero();       ///< ω_out [rad/s]
  Eigen::Vector3d normal = -Eigen::Vector3d::UnitX();        ///< racket normal (towards the robot)
  Eigen::Vector3d racket_velocity = Eigen::Vector3d::Zero(); ///< [m/s]
  Eigen::Vector3d racket_center = Eigen::Vector3d::Zero();   ///< at contact [m]
  Eigen::Vector3d crossing = Eigen::Vector3d::Zero();        ///< where the modelled ball crosses x_h [m]
  double crossing_time = 0.0;  ///< from the contact [s]
  double bounce_x = 0.0;       ///< [m]
  double residual = 0.0;       ///< ‖r‖ [m]
  int iterations = 0;
};

class StrokeAim {
 public:
  /// `robot_side`: the flight model and the robot's hitting plane; `contact`: the nominal contact
  /// coefficients (HittingStateConfig::nominal) and tolerances.
  StrokeAim(const prediction::PredictionConfig& robot_side, const planning::HittingStateConfig& contact,
            const models::TableConfig& table, const models::RacketGeometry& racket);
  ~StrokeAim();

  /// Ball at the contact: position p, velocity v_in and spin ω_in. Target (y_t, z_t), bounce x_b.
  /// `guess`, when given, starts Newton there (e.g. the last solution for the same target: a
  /// refined contact prediction then needs one or two steps instead of five or six).
  bool Solve(const Eigen::Vector3d& p, const Eigen::Vector3d& v_in, const Eigen::Vector3d& w_in,
             const Eigen::Vector2d& target, double bounce_x, AimResult* out,
             const Eigen::Vector3d* guess = nullptr) const;

  double tolerance = 1e-3;  ///< Newton stops at ‖r‖ ≤ this [m]
  double accept = 1e-2;     ///< a solution is accepted with ‖r‖ ≤ this (AimResult::residual) [m]
  int max_iterations = 12;

 private:
  // r(v) and whether the flight is valid; the spin after contact is written to *w_out.
  bool Residual(const Eigen::Vector3d& p, const Eigen::Vector3d& v_in, const Eigen::Vector3d& w_in,
                const Eigen::Vector3d& v, const Eigen::Vector2d& target, double bounce_x, Eigen::Vector3d* r,
                Eigen::Vector3d* w_out) const;

  prediction::PredictionConfig config_;
  prediction::FlightPredictor predictor_;
  planning::RacketHittingState contact_;
  models::RacketGeometry racket_;
  double ball_radius_;
  std::unique_ptr<prediction::FlightPrediction> scratch_;
};

}  // namespace ttbot::sim
