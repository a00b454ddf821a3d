#include "sim/opponent/opponent.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace ttbot::sim {
namespace {

// The world turned by 180° about z: the opponent's side becomes the robot's.
Eigen::Vector3d Mirror(const Eigen::Vector3d& v) { return {-v.x(), -v.y(), v.z()}; }

double Smoothstep(double s) {
  s = std::clamp(s, 0.0, 1.0);
  return s * s * (3 - 2 * s);
}

Eigen::Vector3d Slerp(const Eigen::Vector3d& a, const Eigen::Vector3d& b, double s) {
  const Eigen::Quaterniond q = Eigen::Quaterniond::FromTwoVectors(a, b);
  return Eigen::Quaterniond::Identity().slerp(s, q) * a;
}

prediction::PredictionConfig MirroredConfig(const prediction::PredictionConfig& robot_side, double contact_x) {
  prediction::PredictionConfig c = robot_side;
  c.hitting_plane_x = -contact_x;
  c.workspace.shape = prediction::WorkspaceShape::kBox;
  c.workspace.box_min = {-4.0, -3.0, 0.0};
  c.workspace.box_max = {4.0, 3.0, 4.0};
  c.min_reaction_time = 0.0;
  return c;
}

constexpr double kReplanInterval = 0.02;  // [s]
constexpr double kReturnDuration = 0.6;   // [s]

}  // namespace

Opponent::Opponent(const sim::OpponentConfig& config, const prediction::PredictionConfig& robot_side,
                   const planning::HittingStateConfig& contact, const models::TableConfig& table,
                   const models::RacketGeometry& racket, uint64_t seed)
    : config_(config),
      profile_(config.profiles.at(static_cast<std::size_t>(config.PlayerIndex()))),
      player_index_(config.PlayerIndex()),
      mirrored_(MirroredConfig(robot_side, profile_.contact_x)),
      predictor_(mirrored_),
      prediction_(std::make_unique<prediction::FlightPrediction>()),
      aim_(robot_side, contact, table, racket),
      rng_(seed ^ 0x0990ull),
      robot_plane_x_(robot_side.hitting_plane_x),
      ready_p_(Eigen::Vector3d(config.ready_position.data())) {
  profile_.Check();
  Reset(0.0);
}

Opponent::~Opponent() = default;

void Opponent::Reset(double t) {
  phase_ = Phase::kReady;
  p_ = ready_p_;
  v_.setZero();
  a_.setZero();
  n_ = ready_n_;
  segment_ = CartesianQuintic(p_, v_, a_, p_, v_, a_, 1.0);
  segment_t0_ = t;
  n0_ = n1_ = n_;
  has_stroke_ = false;
  finished_ = false;
  last_plan_t_ = -1e9;
}

void Opponent::DrawTarget(Eigen::Vector2d* target, int* region) {
  double sum = 0;
  for (double w : profile_.region_weights) sum += w;
  double u = rng_.Uniform(0.0, sum);
  int r = 0;
  while (r < 2 && u >= profile_.region_weights[r]) u -= profile_.region_weights[r++];
  *region = r;
  target->x() = profile_.region_center_y[r] + rng_.Uniform(-profile_.target_y_spread, profile_.target_y_spread);
  target->y() = profile_.target_z + rng_.Uniform(-profile_.target_z_spread, profile_.target_z_spread);
}

bool Opponent::Aim(const Eigen::Vector2d& target, bool warm) {
  const Eigen::Vector3d guess = aim_result_.ball_velocity;
  if (!aim_.Solve(contact_ball_p_, contact_ball_v_, contact_ball_w_, target, bounce_x_, &aim_result_,
                  warm && aim_result_.ok ? &guess : nullptr))
    return false;
  // Execution noise grows with the racket's speed (drawn once per stroke, so a replan keeps it).
  const double speed = aim_result_.racket_velocity.norm();
  contact_velocity_ = aim_result_.racket_velocity + profile_.velocity_noise * speed * velocity_noise_;
  const double angle = profile_.normal_noise_deg * M_PI / 180.0 * speed;
  Eigen::Vector3d axis = normal_noise_ - normal_noise_.dot(aim_result_.normal) * aim_result_.normal;
  const double axis_norm = axis.norm();
  contact_normal_ = axis_norm > 1e-12
                        ? Eigen::AngleAxisd(angle * std::min(axis_norm, 2.0), axis / axis_norm) * aim_result_.normal
                        : aim_result_.normal;
  contact_center_ = aim_result_.racket_center;
  return true;
}

bool Opponent::Plan(double t, const sim::BallTruth& ball) {
  // What the opponent sees: truth plus noise, predicted on the mirrored world.
  prediction::BallSample s;
  s.t = t;
  for (int i = 0; i < 3; ++i) {
    s.pos[i] = ball.state.pos[i] + config_.ball_position_sigma * rng_.Normal();
    s.vel[i] = ball.state.vel[i] + config_.ball_velocity_sigma * rng_.Normal();
  }
  s.pos = Mirror(s.pos);
  s.vel = Mirror(s.vel);
  predictor_.Predict(s, prediction_.get());
  if (!prediction_->valid) return false;
  const prediction::BallSample& c = prediction_->crossing;
  const double tc = c.t;
  if (!has_stroke_) {
    if (tc - t < profile_.forward_s + 0.02) return false;  // too late to start a stroke
    stroke_ = OpponentStroke{};
    stroke_.stroke_id = ++stroke_counter_;
    stroke_.player_index = player_index_;
    DrawTarget(&stroke_.first_target, &stroke_.target_region);
    stroke_.target = stroke_.first_target;
    bounce_base_ = profile_.bounce_x + rng_.Uniform(-profile_.bounce_x_spread, profile_.bounce_x_spread);
    bounce_x_ = bounce_base_;
    jitter_ = profile_.timing_sigma * rng_.Normal();
    for (int i = 0; i < 3; ++i) velocity_noise_[i] = rng_.Normal();
    for (int i = 0; i < 3; ++i) normal_noise_[i] = rng_.Normal();
    late_change_drawn_ = rng_.Uniform01() < profile_.late_change_probability;
    change_fraction_ = rng_.Uniform(0.2, 0.7);
    has_stroke_ = true;
    aimed_ = false;
    change_tried_ = false;
    aim_attempts_ = 0;
    finished_ = false;
    reported_ = false;
  }
  if (!aimed_ && tc - t < profile_.forward_s + 0.02) {
    // No feasible stroke found in time: the opponent lets the ball go (a miss, on the record).
    finished_ = true;
    return false;
  }
  // A refined contact prediction is taken only if the aim for it succeeds; otherwise the stroke
  // keeps the last consistent pair of contact time and racket state.
  const Eigen::Vector3d old_p = contact_ball_p_, old_v = contact_ball_v_, old_w = contact_ball_w_;
  const AimResult old_aim = aim_result_;
  contact_ball_p_ = Mirror(c.pos);
  contact_ball_v_ = Mirror(c.vel);
  contact_ball_w_ = Mirror(c.spin);
  if (!Aim(stroke_.target, /*warm=*/aimed_)) {
    contact_ball_p_ = old_p, contact_ball_v_ = old_v, contact_ball_w_ = old_w;
    aim_result_ = old_aim;
    if (!aimed_) {
      // The target is kept; the next replan tries another bounce depth, then a slightly lower
      // target (some (y, z) cannot be reached through the drawn bounce point: a fold of the map).
      static constexpr double kBounceOffsets[] = {-0.1, 0.1, -0.2, 0.2, -0.3, 0.3};
      const int k = aim_attempts_++ % 7;
      if (k < 6) {
        bounce_x_ = std::clamp(bounce_base_ + kBounceOffsets[k], -1.25, -0.3);
      } else {
        bounce_x_ = bounce_base_;
        stroke_.target.y() -= 0.03;
        stroke_.first_target = stroke_.target;
      }
    }
    return false;
  }
  aimed_ = true;
  stroke_.contact_t = tc + jitter_;  // the human's timing error stays with the stroke
  stroke_.forward_t = stroke_.contact_t - profile_.forward_s;
  if (phase_ == Phase::kReady) stroke_.start_t = std::max(t, stroke_.forward_t - profile_.backswing_s);
  return true;
}

void Opponent::StartSegment(double t, const Eigen::Vector3d& p1, const Eigen::Vector3d& v1, const Eigen::Vector3d& n1,
                            double duration) {
  // Continue from the state of the current segment at t (t may lie before the step's end: a
  // phase change at its scheduled time, not at the step that notices it).
  t = std::max(t, segment_t0_);
  segment_.Evaluate(t - segment_t0_, &p_, &v_, &a_);
  n_ = Slerp(n0_, n1_, Smoothstep((t - segment_t0_) / segment_.duration())).normalized();
  segment_ = CartesianQuintic(p_, v_, a_, p1, v1, Eigen::Vector3d::Zero(), std::max(duration, 1e-3));
  segment_t0_ = t;
  n0_ = n_;
  n1_ = n1;
}

void Opponent::StartBackswing(double t) {
  // Mostly the same pose for every target, with `early_cue` of the contact pose pulled back
  // along the racket's velocity (world/opponent_config.h).
  const Eigen::Vector3d generic = ready_p_ + Eigen::Vector3d(profile_.backswing_offset.data());
  const Eigen::Vector3d specific = contact_center_ - 0.5 * profile_.forward_s * contact_velocity_;
  StartSegment(t, generic + profile_.early_cue * (specific - generic), Eigen::Vector3d::Zero(),
               Slerp(ready_n_, contact_normal_, profile_.early_cue), stroke_.forward_t - t);
}

void Opponent::Update(double t, double dt, const sim::BallTruth& ball, Eigen::Vector3d* center,
                      Eigen::Quaterniond* orientation) {
  const double tn = t + dt;
  // Watch the incoming ball and (re)plan until the forward swing starts.
  const bool incoming = ball.in_play && ball.state.vel.x() > 0.5 && ball.state.pos.x() < profile_.contact_x - 0.05;
  if ((phase_ == Phase::kReady || phase_ == Phase::kBackswing) && incoming && tn - last_plan_t_ >= kReplanInterval) {
    last_plan_t_ = tn;
    const bool planned = Plan(t, ball);  // the ball state is the one at t, before this step
    if (planned && phase_ == Phase::kBackswing && stroke_.forward_t - tn > 0.02) {
      StartBackswing(tn);  // the backswing pose follows the refined contact state
    }
  }

  switch (phase_) {
    case Phase::kReady:
      if (has_stroke_ && aimed_ && tn >= stroke_.start_t) {
        stroke_.start_t = tn;
        StartBackswing(tn);
        phase_ = Phase::kBackswing;
      }
      break;
    case Phase::kBackswing:
      if (tn >= stroke_.forward_t) {
        StartSegment(stroke_.forward_t, contact_center_, contact_velocity_, contact_normal_,
                     stroke_.contact_t - stroke_.forward_t);
        phase_ = Phase::kForward;
      }
      break;
    case Phase::kForward:
      if (late_change_drawn_ && !change_tried_ && tn >= stroke_.forward_t + change_fraction_ * profile_.forward_s &&
          stroke_.contact_t - tn > 0.02) {
        // A late change of mind: a new target, the rest of the swing replanned from here. Only a
        // change that could be aimed counts (else the swing goes on to the first target).
        change_tried_ = true;
        Eigen::Vector2d target;
        int region = 1;
        DrawTarget(&target, &region);
        const AimResult old_aim = aim_result_;
        if (Aim(target, /*warm=*/false)) {
          stroke_.late_change = true;
          stroke_.change_t = tn;
          stroke_.target = target;
          stroke_.target_region = region;
          StartSegment(tn, contact_center_, contact_velocity_, contact_normal_, stroke_.contact_t - tn);
        } else {
          aim_result_ = old_aim;
        }
      }
      if (tn >= stroke_.contact_t) {
        StartSegment(stroke_.contact_t, contact_center_ + 0.5 * profile_.follow_s * contact_velocity_,
                     Eigen::Vector3d::Zero(), contact_normal_, profile_.follow_s);
        phase_ = Phase::kFollow;
      }
      break;
    case Phase::kFollow:
      if (tn >= segment_t0_ + segment_.duration()) {
        StartSegment(segment_t0_ + segment_.duration(), ready_p_, Eigen::Vector3d::Zero(), ready_n_, kReturnDuration);
        phase_ = Phase::kReturn;
        if (has_stroke_ && !stroke_.hit && !reported_) finished_ = true;  // the swing is over: a miss
      }
      break;
    case Phase::kReturn:
      if (tn >= segment_t0_ + segment_.duration()) {
        phase_ = Phase::kReady;
        if (!finished_) has_stroke_ = false;
      }
      break;
  }
  // A late change that was drawn but not reached keeps change_t = 0 and late_change = false.
  segment_.Evaluate(tn - segment_t0_, &p_, &v_, &a_);
  n_ = Slerp(n0_, n1_, Smoothstep((tn - segment_t0_) / segment_.duration())).normalized();
  *center = p_;
  *orientation = Eigen::Quaterniond::FromTwoVectors(Eigen::Vector3d::UnitZ(), n_);
}

void Opponent::AbandonStroke() {
  if (has_stroke_ && !stroke_.hit && !reported_) finished_ = true;
}

void Opponent::OnContact(double t) {
  if (!has_stroke_ || stroke_.hit || reported_) return;
  stroke_.hit = true;
  finished_ = true;
}

bool Opponent::TakeStroke(OpponentStroke* out) {
  if (!finished_) return false;
  finished_ = false;
  reported_ = true;
  *out = stroke_;
  if (phase_ == Phase::kReturn || phase_ == Phase::kReady) has_stroke_ = false;
  return true;
}

}  // namespace ttbot::sim
