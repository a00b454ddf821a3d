#pragma once
// Ball state estimation from triangulated 3D ball points: an extended Kalman filter on the
// flight model, or (selectable) the sliding quadratic fit the striking-point paper used.
//
// State, world frame (x towards the opponent, z up), SI units:
//   estimate_spin (default):  x = (p, v, ω) ∈ R⁹, ω the spin [rad/s];
//   !estimate_spin:           x = (p, v) ∈ R⁶; the unmodelled Magnus force goes into the
//                             process noise (the filter as it was before spin; same numbers).
//
// Process model: the one flight model of the world's truth (models/ball_flight.h),
//   ṗ = v,   v̇ = a(v, ω) = −g e_z − k_D ‖v‖ v + k_M (ω × v),   ω̇ = 0   (+ noise),
// with k_D and k_M the NOMINAL coefficients of `ball` (k_M := 0 in the 6-state filter),
// discretised by ONE classical RK4 step per substep h (the interval between two measurements
// is cut into n = ⌈Δt / max_step⌉ equal substeps). The transition Jacobian F is the exact
// derivative of that RK4 map, stage by stage (models::FlightStepRk4Jacobian), with
//   ∂a/∂v = −k_D (‖v‖ I + v vᵀ/‖v‖) + k_M [ω]ₓ,    ∂a/∂ω = −k_M [v]ₓ
// ([u]ₓ the cross-product matrix, u × w = [u]ₓ w; ω is constant over the step, so the stages
// carry ∂v_i/∂ω too), so state and covariance use the same discretisation. Process noise:
// white acceleration of spectral density q = accel_noise² [m²/s³] per axis and a spin random
// walk of density q_ω = spin_noise² [rad²/s³],
//   Q(h) = [[q h³/3 I, q h²/2 I, 0], [q h²/2 I, q h I, 0], [0, 0, q_ω h I]],  P ← F P Fᵀ + Q(h).
// ω ∥ v is not observable in flight (ω × v = 0); it keeps its prior until a bounce turns v.
//
// Table bounce: when a substep takes the ball's lowest point through the table top,
// g(x) = z − r − table.height from > 0 to ≤ 0, and the crossing lies within |x| ≤ length/2,
// |y| ≤ width/2, the substep is split at the impact time τ (safeguarded Newton on g of the
// RK4 map of length τ, to |g| ≤ 1e-12 m). At the impact the rebound is models::ApplyBallContact
// (Nakashima et al. 2010) on the static table with the estimated spin (zero in the 6-state
// filter), and the covariance goes through the saltation matrix of that hybrid transition
// (guard normal n = e_z in state space),
//   Ξ = D_R + (f⁺ − D_R f⁻) nᵀ / (nᵀ f⁻),   f∓ = (v∓, a(v∓, ω∓)[, 0]),
// where D_R = blockdiag(I, ∂(v⁺, ω⁺)/∂(v⁻, ω⁻)) is the Jacobian of the impulse. With the
// contact-point slip u_t = (v_x − r ω_y, v_y + r ω_x) and jt = J_t / m:
//   rolling (0.4 ‖u_t‖ ≤ μ(1+e)(−v_z)):  jt = −0.4 u_t;
//   sliding:                            jt = μ (1+e) v_z û_t;
//   v_t⁺ = v_t + jt,  v_z⁺ = −e v_z,  ω_x⁺ = ω_x + 3/(2r) jt_y,  ω_y⁺ = ω_y − 3/(2r) jt_x,
//   ω_z⁺ = ω_z (thin shell I = 2/3 m r²), differentiated analytically (zero spin: rolling
// diag(0.6, 0.6, −e) on v; models::BallContactJacobian). Then P ← Ξ P Ξᵀ + Q_b with Q_b = diag(0, 0, 0, σ_t², σ_t², σ_n²
// [, σ_ω², σ_ω², σ_ω²]) (bounce_vel_sigma_*, bounce_spin_sigma), the inflation that covers the
// per-serve spread of restitution and friction (and, without spin, the unknown spin).
//
// Measurement: z = p + w, w ~ N(0, σ² I) (R = measurement_sigma² I). Innovation y = z − p̂,
// S = P_pp + R, Mahalanobis d² = yᵀ S⁻¹ y. d² > gate_chi2 (χ², 3 dof) rejects the point
// (counted); otherwise the Kalman update in Joseph form, P ← (I − K H) P (I − K H)ᵀ + K R Kᵀ.
//
// Initialisation: the first init_points measurements of a flight, fitted per axis by least
// squares with p(τ) = c₀ + c₁ τ + c₂ τ²/2, τ = t_i − t_last; x = (c₀, c₁[, 0]) at the last
// point and P = σ² (AᵀA)⁻¹ restricted to (c₀, c₁) (cross terms per axis, none across axes)
// [, spin_prior_sigma² I for ω, uncorrelated].
// Estimator "polyfit" (the paper's estimator): the same fit over the last polyfit_window
// accepted points since the last bounce replaces the Kalman update (always the 6-state model:
// estimate_spin applies to the EKF only, a spin that no update corrects would stay at its
// prior); between measurements and through a bounce the state is still propagated by the model above (which also gates), and until
// init_points post-bounce points exist the propagated state stands.
//
// New flight: d² > reinit_chi2 on reinit_frames consecutive measurements (a hit, a new serve)
// restarts the initialisation from those measurements (by default reinit_chi2 = gate_chi2:
// K gated points in a row also recover from a bad initial fit, which the gate alone would
// lock out; raise it to restart only on points far outside the gate); no accepted point for lost_timeout
// makes the track kLost (the next measurement starts a new one); Reset(t) drops the track and
// ignores measurements older than t.
//
// Update and Predict allocate nothing (fixed-size Eigen, fixed buffers).
//
// Loop (one camera frame):
//   Update(t, z):  kEmpty/kLost → first init point;  kInitialising → collect, fit at N;
//                  kTracking → propagate to t (with bounces), gate, update or reject.

#include <Eigen/Core>
#include <array>
#include <cstdint>
#include <string>

#include "common/enum_names.h"
#include "common/serialize.h"
#include "models/ball_model.h"
#include "models/table.h"

namespace ttbot::perception {

/// The filter's estimator: the spin EKF, or the striking-point paper's polynomial fit.
enum class BallEstimator { kEkf, kPolyfit };
inline const auto& EnumNames(BallEstimator) {
  static constexpr std::array<common::EnumName<BallEstimator>, 2> k = {{{BallEstimator::kEkf, "ekf"}, {BallEstimator::kPolyfit, "polyfit"}}};
  return k;
}

struct BallFilterConfig {
  static constexpr int kMaxPoints = 16;  ///< capacity of the init / fit / outlier buffers

  BallEstimator estimator = BallEstimator::kEkf;
  models::BallCoefficients ball;        ///< gravity, radius, k_drag, table restitution/friction
  models::TableConfig table;            ///< table top for the bounce
  double max_step = 0.005;             ///< longest RK4 substep [s]
  double accel_noise = 0.2;            ///< white-acceleration density √q [m/s^1.5]
  double measurement_sigma = 0.002;    ///< σ of each position coordinate [m]
  double gate_chi2 = 16.27;            ///< χ²(3) at 0.999
  int init_points = 4;                 ///< N points of the initial fit
  int polyfit_window = 10;             ///< points of the sliding fit ("polyfit")
  double bounce_vel_sigma_t = 0.3;     ///< tangential velocity inflation at a bounce [m/s]
  double bounce_vel_sigma_n = 0.2;     ///< normal velocity inflation at a bounce [m/s]
  double reinit_chi2 = 16.27;          ///< gated points beyond this count towards a new flight [χ²]
  int reinit_frames = 3;               ///< K consecutive far points start a new flight
  double lost_timeout = 0.1;           ///< no accepted point for this long → kLost [s]
  bool estimate_spin = true;           ///< 9-state (p, v, ω) filter with the Magnus term
  double spin_noise = 5.0;             ///< spin random-walk density [rad/s/√s]
  /// σ of each spin component at initialisation [rad/s]: the launcher's default 20–60 rad/s
  /// within 1σ, its heavy end (~190 rad/s) within 3σ. 150 tracks heavy spin no better and lets
  /// the noise move the weakly observable components early in the flight (worse predictions).
  double spin_prior_sigma = 60.0;
  double bounce_spin_sigma = 10.0;     ///< spin inflation at a bounce, per component [rad/s]

  /// Estimator name, buffer sizes ≤ kMaxPoints, gate_chi2 ≤ reinit_chi2, positive σ and step.
  /// Throws std::invalid_argument.
  void Check() const;

  template <class A> void Serialize(A* a) {
    using common::Limits;
    a->Visit("estimator", &estimator, "ball state estimator: ekf or polyfit");
    a->Visit("ball", &ball, "nominal ball coefficients of the process model (Magnus only with estimate_spin)");
    a->Visit("table", &table, "table geometry for the bounce");
    a->Visit("max_step", &max_step, "longest RK4 substep of the prediction [s]", Limits::Range(1e-4, 0.05));
    a->Visit("accel_noise", &accel_noise, "white-acceleration process noise density sqrt(q) [m/s^1.5]",
             Limits::Range(0.0, 100.0));
    a->Visit("measurement_sigma", &measurement_sigma, "std of each triangulated coordinate [m]",
             Limits::Range(1e-5, 0.1));
    a->Visit("gate_chi2", &gate_chi2, "Mahalanobis gate, chi-square with 3 dof [1]", Limits::Range(0.1, 1e4));
    a->Visit("init_points", &init_points, "points of the initial quadratic fit [1]", Limits::Range(3, kMaxPoints));
    a->Visit("polyfit_window", &polyfit_window, "points of the sliding fit of the polyfit estimator [1]",
             Limits::Range(3, kMaxPoints));
    a->Visit("bounce_vel_sigma_t", &bounce_vel_sigma_t, "tangential velocity std added at a bounce [m/s]",
             Limits::Range(0.0, 10.0));
    a->Visit("bounce_vel_sigma_n", &bounce_vel_sigma_n, "normal velocity std added at a bounce [m/s]",
             Limits::Range(0.0, 10.0));
    a->Visit("reinit_chi2", &reinit_chi2, "Mahalanobis distance that counts towards a new flight [1]",
             Limits::Range(0.1, 1e8));
    a->Visit("reinit_frames", &reinit_frames, "consecutive far points that start a new flight [1]",
             Limits::Range(1, kMaxPoints));
    a->Visit("lost_timeout", &lost_timeout, "no accepted point for this long loses the track [s]",
             Limits::Range(1e-3, 10.0));
    a->Visit("estimate_spin", &estimate_spin, "estimate the spin: 9-state (p, v, w) filter with the Magnus term");
    a->Visit("spin_noise", &spin_noise, "spin random-walk density [rad/s/sqrt(s)]", Limits::Range(0.0, 1e4));
    a->Visit("spin_prior_sigma", &spin_prior_sigma, "std of each spin component at initialisation [rad/s]",
             Limits::Range(1e-3, 1e4));
    a->Visit("bounce_spin_sigma", &bounce_spin_sigma, "spin std added per component at a bounce [rad/s]",
             Limits::Range(0.0, 1e4));
  }
};

/// The filter's belief at time t.
struct BallEstimate {
  double t = 0;
  Eigen::Vector3d pos = Eigen::Vector3d::Zero();
  Eigen::Vector3d vel = Eigen::Vector3d::Zero();
  Eigen::Matrix<double, 6, 6> cov = Eigen::Matrix<double, 6, 6>::Zero();  ///< of (p, v)
  /// Spin [rad/s]; zeros when not estimated (!estimate_spin).
  Eigen::Vector3d spin = Eigen::Vector3d::Zero();
  Eigen::Matrix3d spin_cov = Eigen::Matrix3d::Zero();  ///< of ω; zeros when not estimated
  /// Cov(ω, (p, v)); with cov and spin_cov the full 9×9 [[cov, spin_pv_covᵀ], [spin_pv_cov, spin_cov]].
  Eigen::Matrix<double, 3, 6> spin_pv_cov = Eigen::Matrix<double, 3, 6>::Zero();
};

class BallFilter {
 public:
  using Vec6 = Eigen::Matrix<double, 6, 1>;
  using Mat6 = Eigen::Matrix<double, 6, 6>;
  using Vec9 = Eigen::Matrix<double, 9, 1>;
  using Mat9 = Eigen::Matrix<double, 9, 9>;
  enum class Status { kEmpty, kInitialising, kTracking, kLost };
  /// What Update did with the measurement.
  enum class Outcome { kIgnored, kInitPoint, kInitialised, kAccepted, kRejected, kNewFlight };

  /// Checks the config (std::invalid_argument).
  explicit BallFilter(const BallFilterConfig& config);

  /// Processes the measurement z [m] taken at t [s]. Times must increase; an older or equal
  /// t (or one before Reset's t) is ignored. Allocation-free.
  Outcome Update(double t, const Eigen::Vector3d& z);

  /// The estimate propagated to t ≥ time() (bounces included) without changing the filter.
  /// False (and *out untouched) while there is no track (kEmpty, kInitialising). Allocation-free.
  bool Predict(double t, BallEstimate* out) const;

  /// Drops the track; measurements before t are ignored.
  void Reset(double t);

  Status status() const { return status_; }
  /// Current estimate (valid in kTracking / kLost).
  const BallEstimate& estimate() const { return est_; }
  double time() const { return est_.t; }
  const BallFilterConfig& config() const { return config_; }

  int64_t rejected() const { return rejected_; }     ///< gated measurements
  int64_t new_flights() const { return new_flights_; }  ///< re-initialisations (K far points)
  int64_t bounces() const { return bounces_; }       ///< bounces applied to the track
  int64_t ignored() const { return ignored_; }       ///< out-of-order / pre-Reset points
  /// Time of the first point of the current track's initial fit (valid once it is kTracking).
  double track_start_time() const { return track_start_t_; }

  // Building blocks, public for tests and the Python reference comparison.
  /// One RK4 step of length h of the spin-free model (drag and gravity); `jac` (if not null) gets
  /// ∂x⁺/∂x (models::FlightStepRk4Jacobian).
  static Vec6 StepRk4(const models::BallCoefficients& c, const Vec6& x, double h, Mat6* jac);
  /// One RK4 step of length h of the spin model x = (p, v, ω) (Magnus with c.k_magnus);
  /// `jac` (if not null) gets ∂x⁺/∂x (models::FlightStepRk4Jacobian).
  static Vec9 StepRk4Spin(const models::BallCoefficients& c, const Vec9& x, double h, Mat9* jac);
  /// Zero-spin table rebound of v (through models::ApplyBallContact) and ∂v⁺/∂v.
  static Eigen::Vector3d Rebound(const models::BallCoefficients& c, const Eigen::Vector3d& v,
                                 Eigen::Matrix3d* jac);
  /// Table rebound of (v, ω) with spin (models::ApplyBallContact): (v⁺, ω⁺) into *vw_out
  /// (may alias vw) and ∂(v⁺, ω⁺)/∂(v, ω) into `jac` (if not null).
  static void ReboundSpin(const models::BallCoefficients& c, const Vec6& vw, Vec6* vw_out, Mat6* jac);
  /// The full 9×9 covariance of (p, v, ω) of an estimate (spin blocks zero without spin).
  static Mat9 FullCovariance(const BallEstimate& e);
  /// Quadratic fit of n points (t[i], z[i]), i = 0..n−1 (n ≥ 3), at t[n−1]: state and
  /// σ²(AᵀA)⁻¹ covariance of (c₀, c₁) per axis; `accel` (if not null) gets c₂.
  static void PolyFit(const double* t, const Eigen::Vector3d* z, int n, double sigma, Vec6* x, Mat6* cov,
                      Eigen::Vector3d* accel = nullptr);

 private:
  // Propagates (x, P) (N = 6 or 9) from t0 to t1 with substeps and bounces; returns the
  // number of bounces.
  template <int N>
  int Propagate(double t0, double t1, Eigen::Matrix<double, N, 1>* x, Eigen::Matrix<double, N, N>* P) const;
  // One substep of length h with at most one bounce.
  template <int N>
  bool Substep(double h, Eigen::Matrix<double, N, 1>* x, Eigen::Matrix<double, N, N>* P) const;
  // est_ ↔ N-state.
  template <int N>
  void Load(Eigen::Matrix<double, N, 1>* x, Eigen::Matrix<double, N, N>* P) const;
  template <int N>
  static void Store(const Eigen::Matrix<double, N, 1>& x, const Eigen::Matrix<double, N, N>& P, BallEstimate* e);
  // Update in kTracking: propagate to t, gate, new flight, correct.
  template <int N>
  Outcome Track(double t, const Eigen::Vector3d& z);
  void StartInit(double t, const Eigen::Vector3d& z);
  Outcome InitPoint(double t, const Eigen::Vector3d& z);
  void FitWindow();

  BallFilterConfig config_;
  models::BallCoefficients model_;  // k_M = 0 without spin
  bool polyfit_ = false;
  bool spin_ = false;
  Eigen::Matrix3d r_;
  Status status_ = Status::kEmpty;
  BallEstimate est_;
  double reset_t_;
  double last_accept_t_ = 0;
  double track_start_t_ = 0;
  // Init points, then (polyfit) the sliding window since the last bounce, oldest first.
  std::array<double, BallFilterConfig::kMaxPoints> win_t_{};
  std::array<Eigen::Vector3d, BallFilterConfig::kMaxPoints> win_z_{};
  int win_n_ = 0;
  // The last consecutive far (d² > reinit_chi2) points, oldest first.
  std::array<double, BallFilterConfig::kMaxPoints> far_t_{};
  std::array<Eigen::Vector3d, BallFilterConfig::kMaxPoints> far_z_{};
  int far_n_ = 0;
  int64_t rejected_ = 0, new_flights_ = 0, bounces_ = 0, ignored_ = 0;
};

const char* StatusName(BallFilter::Status s);
const char* OutcomeName(BallFilter::Outcome o);

}  // namespace ttbot::perception
