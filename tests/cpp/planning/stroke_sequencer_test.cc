// Movement phases: the reference is continuous across every phase change, a preparation move
// always completes, and a late decision leaves a shorter (harder) hitting movement.
#include "planning/stroke_sequencer.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <limits>
#include <vector>

namespace ttbot::planning {
namespace {

using decision::PreparationPose;

SequencerConfig TestConfig() {
  SequencerConfig c;
  c.preparation_q[0] = {0.5, -0.5, 0.2, 1.5, 0.1, 0.2, 0.0};
  c.preparation_q[1] = {0.0, -0.6, 0.0, 1.6, 0.0, 0.1, 0.0};
  c.preparation_q[2] = {-0.5, -0.5, -0.2, 1.5, -0.1, 0.2, 0.0};
  return c;
}

JointState HitState() {
  JointState h;
  h.q << 0.3, -0.2, 0.1, 1.2, 0.2, 0.3, 0.1;
  h.qd << 2.0, 1.0, 0.5, -1.0, 0.0, 0.5, 0.0;
  return h;
}

// Runs 500 Hz ticks from t0 to t1, checking that between ticks q and q̇ change only as their
// own derivatives allow (no jumps at phase changes), and returns the phases seen.
std::vector<Phase> RunTicks(StrokeSequencer* s, double t0, double t1, JointState* last) {
  std::vector<Phase> seen;
  const double dt = 0.002;
  JointState prev = s->Desired(t0);
  for (double t = t0 + dt; t <= t1 + 1e-9; t += dt) {
    const JointState& d = s->Desired(t);
    const double v = std::max(d.qd.cwiseAbs().maxCoeff(), prev.qd.cwiseAbs().maxCoeff());
    const double a = std::max(d.qdd.cwiseAbs().maxCoeff(), prev.qdd.cwiseAbs().maxCoeff());
    EXPECT_LE((d.q - prev.q).cwiseAbs().maxCoeff(), 1.2 * v * dt + a * dt * dt + 1e-9) << "jump in q at t=" << t;
    EXPECT_LE((d.qd - prev.qd).cwiseAbs().maxCoeff(), 1.5 * a * dt + 1e-6) << "jump in qd at t=" << t;
    if (seen.empty() || seen.back() != s->phase()) seen.push_back(s->phase());
    prev = d;
  }
  *last = prev;
  return seen;
}

TEST(StrokeSequencer, FullStrokeRunsEveryPhaseContinuously) {
  const SequencerConfig c = TestConfig();
  const JointVector awaiting = JointVector::Zero();
  StrokeSequencer s(c, awaiting);
  s.StartPreparation(PreparationPose::kForehand, 0.0);
  s.SetHitTarget(HitState(), 1.0, 0.0);
  JointState last;
  const auto phases = RunTicks(&s, 0.0, 0.99, &last);
  EXPECT_EQ(phases, (std::vector<Phase>{Phase::kPreparing, Phase::kReady, Phase::kHitting}));
  EXPECT_NEAR(s.hitting_start_time(), 1.0 - c.hit_duration_s, 0.0021);
  // At the hitting time the reference is the hitting state.
  const JointState& at_hit = s.Desired(1.0);
  EXPECT_LT((at_hit.q - HitState().q).norm(), 1e-9);
  EXPECT_LT((at_hit.qd - HitState().qd).norm(), 1e-9);
  const auto after = RunTicks(&s, 1.0, 3.0, &last);
  EXPECT_EQ(after, (std::vector<Phase>{Phase::kFollowThrough, Phase::kReturning, Phase::kAwaiting}));
  EXPECT_LT((last.q - awaiting).norm(), 1e-12);
}

TEST(StrokeSequencer, PreparationCompletesBeforeALateHit) {
  const SequencerConfig c = TestConfig();
  StrokeSequencer s(c, JointVector::Zero());
  // Decision at 0.5 s for a hit at 1.0 s: preparation ends at 0.9 s, so the hitting movement
  // gets 0.1 s instead of 0.4 s.
  JointState last;
  RunTicks(&s, 0.0, 0.5, &last);
  s.StartPreparation(PreparationPose::kBackhand, 0.5);
  s.SetHitTarget(HitState(), 1.0, 0.5);
  // What the planner checks before handing a target over is the movement that will run.
  Quintic planned;
  ASSERT_TRUE(s.PlanHittingMovement(HitState(), 1.0, 0.5, &planned));
  s.StartPreparation(PreparationPose::kForehand, 0.6);  // cannot be undone: ignored
  RunTicks(&s, 0.5, 0.95, &last);
  EXPECT_EQ(s.pose(), PreparationPose::kBackhand);
  EXPECT_EQ(s.phase(), Phase::kHitting);
  EXPECT_NEAR(s.hitting_start_time(), 0.5 + c.preparation_duration_s, 0.0021);
  EXPECT_NEAR(s.hitting_movement().duration(), 1.0 - 0.5 - c.preparation_duration_s, 0.0021);
  EXPECT_NEAR(planned.duration(), s.hitting_movement().duration(), 0.0021);  // up to one 2 ms tick
  EXPECT_LE((planned.start().q - s.hitting_movement().start().q).cwiseAbs().maxCoeff(), 1e-12);
  EXPECT_LE(planned.start().qd.cwiseAbs().maxCoeff(), 1e-12);
  // Less time, more acceleration: compare with the on-time plan's peak.
  const Quintic on_time(s.hitting_movement().start(), HitState(), c.hit_duration_s);
  EXPECT_GT(s.hitting_movement().Peaks().acceleration.maxCoeff(), 4.0 * on_time.Peaks().acceleration.maxCoeff());
}

TEST(StrokeSequencer, TheEarliestReachableHitLeavesTheShortestHittingMovement) {
  const SequencerConfig c = TestConfig();
  StrokeSequencer s(c, JointVector::Zero());
  const double inf = std::numeric_limits<double>::infinity();
  EXPECT_EQ(s.EarliestReachableHit(0.1), -inf);  // awaiting: no pose, no timing yet
  JointState last;
  RunTicks(&s, 0.0, 0.5, &last);
  s.StartPreparation(PreparationPose::kForehand, 0.5);
  RunTicks(&s, 0.5, 0.6, &last);
  ASSERT_EQ(s.phase(), Phase::kPreparing);
  // Preparing: the preparation ends at 0.9 s, then the hitting movement needs min_hit_duration_s.
  EXPECT_DOUBLE_EQ(s.EarliestReachableHit(0.6), 0.5 + c.preparation_duration_s + c.min_hit_duration_s);
  // A point there gets a hitting movement of exactly that length. The sequencer itself refuses
  // only a point at the preparation's end (less than 1 ms left); the bound is the selector's.
  Quintic planned;
  const double t_min = s.EarliestReachableHit(0.6);
  ASSERT_TRUE(s.PlanHittingMovement(HitState(), t_min, 0.6, &planned));
  EXPECT_NEAR(planned.duration(), c.min_hit_duration_s, 1e-12);
  EXPECT_FALSE(s.PlanHittingMovement(HitState(), 0.5 + c.preparation_duration_s, 0.6, &planned));  // "too_late"
  // Ready: from now.
  s.SetHitTarget(HitState(), 2.0, 0.6);
  RunTicks(&s, 0.6, 1.2, &last);
  ASSERT_EQ(s.phase(), Phase::kReady);
  EXPECT_DOUBLE_EQ(s.EarliestReachableHit(1.2), 1.2 + c.min_hit_duration_s);
  // Hitting: replanned from where the movement is, no bound.
  RunTicks(&s, 1.2, 1.7, &last);
  ASSERT_EQ(s.phase(), Phase::kHitting);
  EXPECT_EQ(s.EarliestReachableHit(1.7), -inf);
}

TEST(StrokeSequencer, ReplanningStopsAtTheFreeze) {
  const SequencerConfig c = TestConfig();
  StrokeSequencer s(c, JointVector::Zero());
  s.StartPreparation(PreparationPose::kMiddle, 0.0);
  s.SetHitTarget(HitState(), 1.0, 0.0);
  JointState last;
  RunTicks(&s, 0.0, 0.8, &last);
  JointState moved = HitState();
  moved.q[0] += 0.05;
  s.SetHitTarget(moved, 1.01, 0.8);  // replanned
  EXPECT_DOUBLE_EQ(s.hit_time(), 1.01);
  RunTicks(&s, 0.8, 0.99, &last);
  s.SetHitTarget(HitState(), 1.02, 0.99);  // inside the freeze: ignored
  EXPECT_DOUBLE_EQ(s.hit_time(), 1.01);
  EXPECT_LT((s.Desired(1.01).q - moved.q).norm(), 1e-9);
}

}  // namespace
}  // namespace ttbot::planning
