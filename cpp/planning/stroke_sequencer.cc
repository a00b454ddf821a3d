#include "planning/stroke_sequencer.h"

#include <algorithm>
#include <cmath>
#include <limits>

namespace ttbot::planning {

const char* PhaseName(Phase p) {
  switch (p) {
    case Phase::kAwaiting: return "awaiting";
    case Phase::kPreparing: return "preparing";
    case Phase::kReady: return "ready";
    case Phase::kHitting: return "hitting";
    case Phase::kFollowThrough: return "follow_through";
    case Phase::kReturning: return "returning";
    case Phase::kSafeStop: return "safe_stop";
  }
  return "unknown";
}

StrokeSequencer::StrokeSequencer(const SequencerConfig& config, const JointVector& awaiting_q) : config_(config) {
  awaiting_.q = awaiting_q;
  desired_ = awaiting_;
}

void StrokeSequencer::SetJointLimits(const JointVector& lower, const JointVector& upper) {
  lower_ = lower;
  upper_ = upper;
}

Quintic StrokeSequencer::FollowThrough(const JointState& hit) const {
  double T = config_.follow_through_s;
  for (int j = 0; j < hit.q.size(); ++j) {
    const double room = hit.qd[j] > 0 ? upper_[j] - hit.q[j] : hit.q[j] - lower_[j];
    if (std::abs(hit.qd[j]) * T > 2.0 * room) T = 2.0 * std::max(room, 0.0) / std::abs(hit.qd[j]);
  }
  T = std::max(T, 0.1 * config_.follow_through_s);
  JointState rest;
  rest.q = hit.q + 0.5 * T * hit.qd;
  return Quintic(hit, rest, T);
}

void StrokeSequencer::StartMove(const JointState& to, double duration, double t, Phase phase) {
  move_ = Quintic(desired_, to, duration);
  move_t0_ = t;
  phase_ = phase;
}

void StrokeSequencer::StartPreparation(decision::PreparationPose pose, double t) {
  if (phase_ != Phase::kAwaiting || pose == decision::PreparationPose::kNone) return;
  pose_ = pose;
  JointState prep;
  prep.q = JointVector(config_.preparation_q[static_cast<int>(pose)].data());
  StartMove(prep, config_.preparation_duration_s, t, Phase::kPreparing);
}

void StrokeSequencer::SetHitTarget(const JointState& hit, double t_hit, double t) {
  if (phase_ == Phase::kPreparing || phase_ == Phase::kReady || phase_ == Phase::kAwaiting) {
    target_ = hit;
    t_hit_ = t_hit;
    has_target_ = true;
  } else if (phase_ == Phase::kHitting && t < t_hit - config_.freeze_before_hit_s) {
    desired_ = move_.At(t - move_t0_);  // replan from the reference at t, not at the last tick
    target_ = hit;
    t_hit_ = t_hit;
    StartMove(target_, t_hit_ - t, t, Phase::kHitting);
  }
}

bool StrokeSequencer::PlanHittingMovement(const JointState& hit, double t_hit, double t, Quintic* out) const {
  JointState start;
  double t0 = t;
  switch (phase_) {
    case Phase::kHitting:
      start = move_.At(t - move_t0_);
      break;
    case Phase::kPreparing:  // from the preparation pose, once reached
      start = move_.end();
      t0 = std::max({t, move_t0_ + move_.duration(), t_hit - config_.hit_duration_s});
      break;
    case Phase::kReady:  // desired_ holds the preparation pose
      start = desired_;
      t0 = std::max(t, t_hit - config_.hit_duration_s);
      break;
    default:
      return false;
  }
  if (t_hit - t0 < 1e-3) return false;
  *out = Quintic(start, hit, t_hit - t0);
  return true;
}

double StrokeSequencer::EarliestReachableHit(double t) const {
  switch (phase_) {
    case Phase::kPreparing:
      return std::max(t, move_t0_ + move_.duration()) + config_.min_hit_duration_s;
    case Phase::kReady:
      return t + config_.min_hit_duration_s;
    default:
      return -std::numeric_limits<double>::infinity();
  }
}

void StrokeSequencer::CancelHit(double t) {
  has_target_ = false;
  if (phase_ == Phase::kHitting || phase_ == Phase::kPreparing) desired_ = move_.At(t - move_t0_);  // from the reference at t
  if (phase_ == Phase::kHitting || phase_ == Phase::kReady || phase_ == Phase::kPreparing) {
    StartMove(awaiting_, config_.return_duration_s, t, Phase::kReturning);
  }
}

void StrokeSequencer::SafeStop(double t) {
  has_target_ = false;
  JointState rest;
  rest.q = desired_.q + 0.5 * config_.follow_through_s * desired_.qd;  // decelerate smoothly
  StartMove(rest, config_.follow_through_s, t, Phase::kSafeStop);
}

void StrokeSequencer::ReturnFrom(const JointState& from, double t, double duration) {
  has_target_ = false;
  pose_ = decision::PreparationPose::kNone;
  desired_ = from;
  StartMove(awaiting_, duration, t, Phase::kReturning);
}

const JointState& StrokeSequencer::Desired(double t) {
  const double tau = t - move_t0_;
  switch (phase_) {
    case Phase::kAwaiting:
      desired_ = awaiting_;
      break;
    case Phase::kPreparing:
      desired_ = move_.At(tau);
      if (tau >= move_.duration()) phase_ = Phase::kReady;
      break;
    case Phase::kReady:
      // desired_ holds the preparation pose (the end of the preparation move).
      break;
    case Phase::kHitting:
      desired_ = move_.At(tau);
      if (tau >= move_.duration()) {
        // Follow-through: keep the hitting velocity's direction and come to rest.
        // The follow-through starts at the hit itself, not at the tick that notices it.
        const JointState hit = move_.end();
        const double t_hit = move_t0_ + move_.duration();
        has_target_ = false;
        move_ = FollowThrough(hit);
        move_t0_ = t_hit;
        phase_ = Phase::kFollowThrough;
        desired_ = move_.At(t - t_hit);
      }
      break;
    case Phase::kFollowThrough:
      desired_ = move_.At(tau);
      if (tau >= move_.duration()) StartMove(awaiting_, config_.return_duration_s, t, Phase::kReturning);
      break;
    case Phase::kReturning:
      desired_ = move_.At(tau);
      if (tau >= move_.duration()) {
        phase_ = Phase::kAwaiting;
        pose_ = decision::PreparationPose::kNone;
        desired_ = awaiting_;
      }
      break;
    case Phase::kSafeStop:
      desired_ = move_.At(tau);
      break;
  }
  // The hitting movement starts once the preparation has completed and the hit is near.
  if (has_target_ && (phase_ == Phase::kReady || phase_ == Phase::kAwaiting) &&
      t >= t_hit_ - config_.hit_duration_s) {
    const double duration = std::max(t_hit_ - t, 1e-3);
    StartMove(target_, duration, t, Phase::kHitting);
    desired_ = move_.At(0.0);
  }
  return desired_;
}

}  // namespace ttbot::planning
