#include "perception/ball_filter.h"

#include <Eigen/LU>
#include <algorithm>
#include <cassert>
#include <cmath>
#include <limits>
#include <stdexcept>

#include "models/ball_contact.h"
#include "models/ball_flight.h"

namespace ttbot::perception {

namespace {

using Vec6 = BallFilter::Vec6;
using Mat6 = BallFilter::Mat6;
using Vec9 = BallFilter::Vec9;
using Mat9 = BallFilter::Mat9;
using Eigen::Matrix3d;
using Eigen::Vector3d;
template <int N> using VecN = Eigen::Matrix<double, N, 1>;
template <int N> using MatN = Eigen::Matrix<double, N, N>;

constexpr double kCrossingTolerance = 1e-12;  // [m] on g(τ) at the impact
constexpr int kMaxNewton = 50;

// White-acceleration process noise over h with density q (and a spin random walk of density
// q_w for N = 9).
template <int N>
void AddProcessNoise(double q, double q_w, double h, MatN<N>* P) {
  const double q11 = q * h * h * h / 3.0, q12 = q * h * h / 2.0, q22 = q * h;
  for (int i = 0; i < 3; ++i) {
    (*P)(i, i) += q11;
    (*P)(i, i + 3) += q12;
    (*P)(i + 3, i) += q12;
    (*P)(i + 3, i + 3) += q22;
    if constexpr (N == 9) (*P)(i + 6, i + 6) += q_w * h;
  }
}

template <int N>
void Transform(const MatN<N>& F, MatN<N>* P) { *P = (F * *P * F.transpose()).eval(); }

template <int N>
void Symmetrise(MatN<N>* P) { *P = (0.5 * (*P + P->transpose())).eval(); }

// The flight model of the N-state filter: RK4 step and state derivative f(x).
VecN<6> Step(const models::BallCoefficients& c, const VecN<6>& x, double h, MatN<6>* F) {
  return BallFilter::StepRk4(c, x, h, F);
}
VecN<9> Step(const models::BallCoefficients& c, const VecN<9>& x, double h, MatN<9>* F) {
  return BallFilter::StepRk4Spin(c, x, h, F);
}
template <int N>
VecN<N> Derivative(const models::BallCoefficients& c, const VecN<N>& x) {
  VecN<N> f = VecN<N>::Zero();
  f.template head<3>() = x.template segment<3>(3);
  if constexpr (N == 9)
    f.template segment<3>(3) = models::BallAcceleration(x.template segment<3>(3), x.template tail<3>(), c);
  else
    f.template segment<3>(3) = models::BallAccelerationNoMagnus(x.template segment<3>(3), c);
  return f;
}

// The static table top (normal +z) with the coefficients of `c`.
models::ContactSurface TableSurface(const models::BallCoefficients& c) {
  models::ContactSurface table;
  table.restitution = c.table_restitution;
  table.friction = c.table_friction;
  return table;
}

}  // namespace

void BallFilterConfig::Check() const {
  if (init_points < 3 || init_points > kMaxPoints || polyfit_window < 3 || polyfit_window > kMaxPoints)
    throw std::invalid_argument("BallFilterConfig: init_points and polyfit_window must lie in [3, 16]");
  if (reinit_frames < 1 || reinit_frames > kMaxPoints)
    throw std::invalid_argument("BallFilterConfig: reinit_frames must lie in [1, 16]");
  if (!(reinit_chi2 >= gate_chi2))
    throw std::invalid_argument("BallFilterConfig: reinit_chi2 must be at least gate_chi2");
  if (!(max_step > 0) || !(measurement_sigma > 0) || !(accel_noise >= 0))
    throw std::invalid_argument("BallFilterConfig: max_step, measurement_sigma > 0, accel_noise >= 0");
  if (!(spin_prior_sigma > 0) || !(spin_noise >= 0) || !(bounce_spin_sigma >= 0))
    throw std::invalid_argument("BallFilterConfig: spin_prior_sigma > 0, spin_noise, bounce_spin_sigma >= 0");
}

const char* StatusName(BallFilter::Status s) {
  switch (s) {
    case BallFilter::Status::kEmpty: return "empty";
    case BallFilter::Status::kInitialising: return "initialising";
    case BallFilter::Status::kTracking: return "tracking";
    case BallFilter::Status::kLost: return "lost";
  }
  return "?";
}

const char* OutcomeName(BallFilter::Outcome o) {
  switch (o) {
    case BallFilter::Outcome::kIgnored: return "ignored";
    case BallFilter::Outcome::kInitPoint: return "init_point";
    case BallFilter::Outcome::kInitialised: return "initialised";
    case BallFilter::Outcome::kAccepted: return "accepted";
    case BallFilter::Outcome::kRejected: return "rejected";
    case BallFilter::Outcome::kNewFlight: return "new_flight";
  }
  return "?";
}

BallFilter::BallFilter(const BallFilterConfig& config)
    : config_(config), reset_t_(-std::numeric_limits<double>::infinity()) {
  config_.Check();
  polyfit_ = config_.estimator == BallEstimator::kPolyfit;
  spin_ = config_.estimate_spin && !polyfit_;
  model_ = config_.ball;
  if (!spin_) model_.k_magnus = 0.0;
  r_ = config_.measurement_sigma * config_.measurement_sigma * Matrix3d::Identity();
}

Vec6 BallFilter::StepRk4(const models::BallCoefficients& c, const Vec6& x, double h, Mat6* jac) {
  models::BallState s;  // zero spin: no Magnus term
  s.pos = x.head<3>();
  s.vel = x.tail<3>();
  if (jac) {
    models::FlightStepJacobian J;
    models::FlightStepRk4Jacobian(c, h, &s, &J, /*magnus=*/false);
    jac->setIdentity();
    jac->topRightCorner<3, 3>() = J.pos_vel;
    jac->bottomRightCorner<3, 3>() = J.vel_vel;
  } else {
    models::FlightStepRk4(c, h, &s);
  }
  Vec6 out;
  out << s.pos, s.vel;
  return out;
}

Vector3d BallFilter::Rebound(const models::BallCoefficients& c, const Vector3d& v, Matrix3d* jac) {
  models::BallState s;
  s.vel = v;
  const models::BallState before = s;
  const models::ContactSurface table = TableSurface(c);
  const models::ContactResult r = models::ApplyBallContact(table, c.mass, c.radius, &s);
  if (jac) *jac = models::BallContactJacobian(table, c.radius, before, r).topLeftCorner<3, 3>();
  return s.vel;
}

Vec9 BallFilter::StepRk4Spin(const models::BallCoefficients& c, const Vec9& x, double h, Mat9* jac) {
  models::BallState s;
  s.pos = x.head<3>();
  s.vel = x.segment<3>(3);
  s.spin = x.tail<3>();
  if (jac) {
    models::FlightStepJacobian J;
    models::FlightStepRk4Jacobian(c, h, &s, &J);
    jac->setIdentity();
    jac->block<3, 3>(0, 3) = J.pos_vel;
    jac->block<3, 3>(0, 6) = J.pos_spin;
    jac->block<3, 3>(3, 3) = J.vel_vel;
    jac->block<3, 3>(3, 6) = J.vel_spin;
  } else {
    models::FlightStepRk4(c, h, &s);
  }
  Vec9 out;
  out << s.pos, s.vel, s.spin;
  return out;
}

void BallFilter::ReboundSpin(const models::BallCoefficients& c, const Vec6& vw, Vec6* vw_out, Mat6* jac) {
  models::BallState s;
  s.vel = vw.head<3>();
  s.spin = vw.tail<3>();
  const models::BallState before = s;
  const models::ContactSurface table = TableSurface(c);
  const models::ContactResult r = models::ApplyBallContact(table, c.mass, c.radius, &s);
  if (jac) *jac = models::BallContactJacobian(table, c.radius, before, r);
  vw_out->head<3>() = s.vel;
  vw_out->tail<3>() = s.spin;
}

BallFilter::Mat9 BallFilter::FullCovariance(const BallEstimate& e) {
  Mat9 P;
  P.topLeftCorner<6, 6>() = e.cov;
  P.bottomLeftCorner<3, 6>() = e.spin_pv_cov;
  P.topRightCorner<6, 3>() = e.spin_pv_cov.transpose();
  P.bottomRightCorner<3, 3>() = e.spin_cov;
  return P;
}

void BallFilter::PolyFit(const double* t, const Vector3d* z, int n, double sigma, Vec6* x, Mat6* cov,
                         Vector3d* accel) {
  assert(n >= 3);
  // Scaled basis (1, s, s²/2), s = τ / T, τ = t_i − t_last, T = t_last − t_first, so that the
  // normal matrix stays well conditioned; c₁ = d₁ / T.
  const double t_last = t[n - 1];
  const double T = std::max(t_last - t[0], 1e-9);
  Matrix3d BtB = Matrix3d::Zero();
  Matrix3d Btz = Matrix3d::Zero();  // column j: axis j
  for (int i = 0; i < n; ++i) {
    const double s = (t[i] - t_last) / T;
    const Vector3d b(1.0, s, 0.5 * s * s);
    BtB += b * b.transpose();
    Btz += b * z[i].transpose();
  }
  const Matrix3d inv = BtB.inverse();
  const Matrix3d d = inv * Btz;  // rows: d₀, d₁, d₂; columns: axes
  x->head<3>() = d.row(0).transpose();
  x->tail<3>() = d.row(1).transpose() / T;
  if (accel) *accel = d.row(2).transpose() / (T * T);
  const double s2 = sigma * sigma;
  cov->setZero();
  for (int k = 0; k < 3; ++k) {
    (*cov)(k, k) = s2 * inv(0, 0);
    (*cov)(k, k + 3) = (*cov)(k + 3, k) = s2 * inv(0, 1) / T;
    (*cov)(k + 3, k + 3) = s2 * inv(1, 1) / (T * T);
  }
}

template <int N>
bool BallFilter::Substep(double h, VecN<N>* x, MatN<N>* P) const {
  const double q = config_.accel_noise * config_.accel_noise;
  const double q_w = config_.spin_noise * config_.spin_noise;
  const double floor_z = config_.table.height + model_.radius;
  MatN<N> F;
  const VecN<N> x1 = Step(model_, *x, h, &F);
  const double g0 = (*x)(2) - floor_z, g1 = x1(2) - floor_z;
  if (!(g0 > 0.0 && g1 <= 0.0)) {
    *x = x1;
    Transform<N>(F, P);
    AddProcessNoise<N>(q, q_w, h, P);
    return false;
  }
  // Impact time τ ∈ (0, h]: safeguarded Newton on g(τ) = z(RK4(x, τ)) − r − H, dg/dτ ≈ v_z.
  double lo = 0.0, hi = h;
  double tau = h * g0 / (g0 - g1);
  VecN<N> xc = x1;
  for (int it = 0; it < kMaxNewton; ++it) {
    xc = Step(model_, *x, tau, nullptr);
    const double g = xc(2) - floor_z;
    if (std::abs(g) <= kCrossingTolerance) break;
    if (g > 0) lo = tau; else hi = tau;
    double next = tau - g / xc(5);
    if (!(next > lo && next < hi)) next = 0.5 * (lo + hi);
    tau = next;
  }
  const double half_l = config_.table.half_length(), half_w = config_.table.half_width();
  if (std::abs(xc(0)) > half_l || std::abs(xc(1)) > half_w) {  // past the table: no bounce
    *x = x1;
    Transform<N>(F, P);
    AddProcessNoise<N>(q, q_w, h, P);
    return false;
  }
  // Flight to the impact.
  MatN<N> Fa;
  xc = Step(model_, *x, tau, &Fa);
  Transform<N>(Fa, P);
  AddProcessNoise<N>(q, q_w, tau, P);
  // Impulse and saltation matrix Ξ = D_R + (f⁺ − D_R f⁻) e_zᵀ / v_z⁻.
  const VecN<N> f_in = Derivative<N>(model_, xc);
  const double vz_in = xc(5);
  MatN<N> DR = MatN<N>::Identity();
  if constexpr (N == 9) {
    Mat6 J;
    Vec6 vw = xc.template tail<6>();
    ReboundSpin(model_, vw, &vw, &J);
    xc.template tail<6>() = vw;
    DR.template bottomRightCorner<6, 6>() = J;
  } else {
    Matrix3d Jv;
    xc.template tail<3>() = Rebound(model_, xc.template tail<3>(), &Jv);
    DR.template bottomRightCorner<3, 3>() = Jv;
  }
  const VecN<N> f_out = Derivative<N>(model_, xc);
  MatN<N> Xi = DR;
  Xi.col(2) += (f_out - DR * f_in) / vz_in;
  Transform<N>(Xi, P);
  const double st2 = config_.bounce_vel_sigma_t * config_.bounce_vel_sigma_t;
  (*P)(3, 3) += st2;
  (*P)(4, 4) += st2;
  (*P)(5, 5) += config_.bounce_vel_sigma_n * config_.bounce_vel_sigma_n;
  if constexpr (N == 9) {
    const double sw2 = config_.bounce_spin_sigma * config_.bounce_spin_sigma;
    for (int i = 6; i < 9; ++i) (*P)(i, i) += sw2;
  }
  // The rest of the substep.
  const double rest = h - tau;
  if (rest > 0) {
    MatN<N> Fb;
    xc = Step(model_, xc, rest, &Fb);
    Transform<N>(Fb, P);
    AddProcessNoise<N>(q, q_w, rest, P);
  }
  *x = xc;
  return true;
}

template <int N>
int BallFilter::Propagate(double t0, double t1, VecN<N>* x, MatN<N>* P) const {
  const double dt = t1 - t0;
  if (!(dt > 0)) return 0;
  const int n = std::max(1, static_cast<int>(std::ceil(dt / config_.max_step - 1e-9)));
  const double h = dt / n;
  int bounces = 0;
  for (int i = 0; i < n; ++i) bounces += Substep<N>(h, x, P) ? 1 : 0;
  Symmetrise<N>(P);
  return bounces;
}

template <int N>
void BallFilter::Load(VecN<N>* x, MatN<N>* P) const {
  x->template head<3>() = est_.pos;
  x->template segment<3>(3) = est_.vel;
  if constexpr (N == 9) {
    x->template tail<3>() = est_.spin;
    *P = FullCovariance(est_);
  } else {
    *P = est_.cov;
  }
}

template <int N>
void BallFilter::Store(const VecN<N>& x, const MatN<N>& P, BallEstimate* e) {
  e->pos = x.template head<3>();
  e->vel = x.template segment<3>(3);
  e->cov = P.template topLeftCorner<6, 6>();
  if constexpr (N == 9) {
    e->spin = x.template tail<3>();
    e->spin_cov = P.template bottomRightCorner<3, 3>();
    e->spin_pv_cov = P.template bottomLeftCorner<3, 6>();
  } else {
    e->spin.setZero();
    e->spin_cov.setZero();
    e->spin_pv_cov.setZero();
  }
}

bool BallFilter::Predict(double t, BallEstimate* out) const {
  if (status_ != Status::kTracking && status_ != Status::kLost) return false;
  if (spin_) {
    Vec9 x;
    Mat9 P;
    Load<9>(&x, &P);
    Propagate<9>(est_.t, t, &x, &P);
    Store<9>(x, P, out);
  } else {
    Vec6 x;
    Mat6 P;
    Load<6>(&x, &P);
    Propagate<6>(est_.t, t, &x, &P);
    Store<6>(x, P, out);
  }
  out->t = std::max(t, est_.t);
  return true;
}

void BallFilter::Reset(double t) {
  status_ = Status::kEmpty;
  reset_t_ = t;
  win_n_ = 0;
  far_n_ = 0;
}

void BallFilter::StartInit(double t, const Vector3d& z) {
  status_ = Status::kInitialising;
  win_n_ = 0;
  far_n_ = 0;
  InitPoint(t, z);
}

BallFilter::Outcome BallFilter::InitPoint(double t, const Vector3d& z) {
  win_t_[win_n_] = t;
  win_z_[win_n_] = z;
  ++win_n_;
  if (win_n_ < config_.init_points) return Outcome::kInitPoint;
  Vec6 x;
  Mat6 P;
  const int first = win_n_ - config_.init_points;
  Vector3d acc;
  PolyFit(&win_t_[first], &win_z_[first], config_.init_points, config_.measurement_sigma, &x, &P, &acc);
  // A point far off the fit (an outlier among the first points): slide the window and wait.
  double worst = 0;
  for (int i = first; i < win_n_; ++i) {
    const double tau = win_t_[i] - win_t_[win_n_ - 1];
    const Vector3d p = x.head<3>() + tau * x.tail<3>() + 0.5 * tau * tau * acc;
    worst = std::max(worst, (win_z_[i] - p).squaredNorm() / (config_.measurement_sigma * config_.measurement_sigma));
  }
  if (worst > config_.gate_chi2) {
    std::copy(win_t_.begin() + first + 1, win_t_.begin() + win_n_, win_t_.begin());
    std::copy(win_z_.begin() + first + 1, win_z_.begin() + win_n_, win_z_.begin());
    win_n_ = config_.init_points - 1;
    return Outcome::kInitPoint;
  }
  // Keep the fitted points as the start of the polyfit window.
  if (first > 0) {
    std::copy(win_t_.begin() + first, win_t_.begin() + win_n_, win_t_.begin());
    std::copy(win_z_.begin() + first, win_z_.begin() + win_n_, win_z_.begin());
    win_n_ = config_.init_points;
  }
  track_start_t_ = win_t_[0];
  est_.t = t;
  Store<6>(x, P, &est_);
  if (spin_) est_.spin_cov = config_.spin_prior_sigma * config_.spin_prior_sigma * Matrix3d::Identity();
  last_accept_t_ = t;
  status_ = Status::kTracking;
  return Outcome::kInitialised;
}

void BallFilter::FitWindow() {
  const int n = std::min(win_n_, config_.polyfit_window);
  Vec6 x;
  Mat6 P;
  PolyFit(&win_t_[win_n_ - n], &win_z_[win_n_ - n], n, config_.measurement_sigma, &x, &P);
  est_.pos = x.head<3>();
  est_.vel = x.tail<3>();
  est_.cov = P;
}

BallFilter::Outcome BallFilter::Update(double t, const Vector3d& z) {
  if (t < reset_t_ || (status_ != Status::kEmpty && t <= (status_ == Status::kInitialising ? win_t_[win_n_ - 1] : est_.t))) {
    ++ignored_;
    return Outcome::kIgnored;
  }
  switch (status_) {
    case Status::kEmpty:
    case Status::kLost:
      StartInit(t, z);
      return Outcome::kInitPoint;
    case Status::kInitialising:
      return InitPoint(t, z);
    case Status::kTracking:
      break;
  }
  if (t - last_accept_t_ > config_.lost_timeout) {
    StartInit(t, z);
    return Outcome::kInitPoint;
  }

  return spin_ ? Track<9>(t, z) : Track<6>(t, z);
}

template <int N>
BallFilter::Outcome BallFilter::Track(double t, const Vector3d& z) {
  VecN<N> x;
  MatN<N> P;
  Load<N>(&x, &P);
  const int nb = Propagate<N>(est_.t, t, &x, &P);
  bounces_ += nb;
  if (nb > 0) win_n_ = 0;  // the polyfit window restarts after a bounce
  est_.t = t;
  Store<N>(x, P, &est_);

  const Vector3d y = z - x.template head<3>();
  const Matrix3d S = P.template topLeftCorner<3, 3>() + r_;
  const Matrix3d S_inv = S.inverse();
  const double d2 = y.dot(S_inv * y);
  if (d2 > config_.gate_chi2) {
    ++rejected_;
    if (d2 > config_.reinit_chi2) {
      if (far_n_ == BallFilterConfig::kMaxPoints) {
        std::copy(far_t_.begin() + 1, far_t_.end(), far_t_.begin());
        std::copy(far_z_.begin() + 1, far_z_.end(), far_z_.begin());
        --far_n_;
      }
      far_t_[far_n_] = t;
      far_z_[far_n_] = z;
      ++far_n_;
      if (far_n_ >= config_.reinit_frames) {
        // A new flight: its initialisation starts from the far points.
        ++new_flights_;
        const int n = far_n_;
        status_ = Status::kInitialising;
        win_n_ = 0;
        far_n_ = 0;
        for (int i = 0; i < n; ++i) {
          if (InitPoint(far_t_[i], far_z_[i]) == Outcome::kInitialised) {
            // Later far points (n > init_points) go through the normal update.
            for (int j = i + 1; j < n; ++j) Update(far_t_[j], far_z_[j]);
            break;
          }
        }
        return Outcome::kNewFlight;
      }
    } else {
      far_n_ = 0;
    }
    if (t - last_accept_t_ > config_.lost_timeout) status_ = Status::kLost;
    return Outcome::kRejected;
  }
  far_n_ = 0;
  last_accept_t_ = t;

  if (polyfit_) {
    if (win_n_ == BallFilterConfig::kMaxPoints) {
      std::copy(win_t_.begin() + 1, win_t_.end(), win_t_.begin());
      std::copy(win_z_.begin() + 1, win_z_.end(), win_z_.begin());
      --win_n_;
    }
    win_t_[win_n_] = t;
    win_z_[win_n_] = z;
    ++win_n_;
    if (win_n_ >= config_.init_points) FitWindow();
    return Outcome::kAccepted;
  }

  // Kalman update, Joseph form.
  const Eigen::Matrix<double, N, 3> K = P.template leftCols<3>() * S_inv;
  MatN<N> IKH = MatN<N>::Identity();
  IKH.template leftCols<3>() -= K;
  x += K * y;
  P = (IKH * P * IKH.transpose() + K * r_ * K.transpose()).eval();
  Symmetrise<N>(&P);
  Store<N>(x, P, &est_);
  return Outcome::kAccepted;
}


}  // namespace ttbot::perception
