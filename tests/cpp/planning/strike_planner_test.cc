// The striking pipeline on real served flights (the world's truth at 200 Hz, the arm idle, so
// nothing hits the ball): plans are made, their joint states put the racket where the hitting
// state wants it, the sequencer runs the hitting movement to the predicted hitting time, and an
// unsafe plan is refused with the arm sent back to the awaiting pose.
#include "common/yaml_archive.h"
#include "planning/configured_parts.h"
#include "planning/strike_planner.h"

#include <gtest/gtest.h>

#include <vector>

#include "rt/system_config.h"
#include "sim/world/world.h"

namespace ttbot::planning {
namespace {

using prediction::BallSample;

std::vector<BallSample> ServedFlight(const sim::WorldConfig& c, uint64_t seed) {
  sim::World w(c, 1e-3, seed);
  w.set_serving(false);
  w.ServeNow();
  std::vector<BallSample> states;
  for (int step = 0; step < 3000 && w.ball().in_play && w.ball().state.pos.x() > -2.2; ++step) {
    if (step % 5 == 0) {
      BallSample s;
      s.t = w.time();
      s.pos = w.ball().state.pos;
      s.vel = w.ball().state.vel;
      states.push_back(s);
    }
    w.Step();
  }
  return states;
}

struct Trace {
  int plans = 0, used = 0, refused_plans = 0;
  bool saw_hitting = false;
  double max_racket_error = 0.0;  // IK: FK(q_hit) vs the hitting state's racket centre [m]
  double hit_time = 0.0;
  Phase last_phase = Phase::kAwaiting;
  const char* first_reason = "";
};

// Feeds the flight at 200 Hz and advances the reference at 500 Hz, as rt::System does.
Trace Feed(StrikePlanner* p, const std::vector<BallSample>& flight, const kinematics::RacketIk& ik, double extra_s) {
  Trace tr;
  double t = flight.front().t;
  const double t_end = flight.back().t + extra_s;
  std::size_t k = 0;
  for (; t <= t_end + 1e-9; t += 0.002) {
    p->Desired(t);
    tr.saw_hitting |= p->phase() == Phase::kHitting;
    while (k < flight.size() && flight[k].t <= t + 1e-9) {
      if (p->OnBallState(flight[k], 1, nullptr)) {
        const StrikePlan& plan = p->plan();
        ++tr.plans;
        if (!plan.used && tr.first_reason[0] == '\0') tr.first_reason = plan.reason;
        tr.used += plan.used;
        tr.refused_plans += !plan.safe && plan.reason[0] != '\0' && p->refused();
        if (plan.used) {
          Eigen::Vector3d pos, n;
          ik.RacketPose(plan.hit_state.q, &pos, &n);
          // The blade centre sits r + half-thickness behind the ball along the normal.
          const Eigen::Vector3d ball = pos + (0.020 + models::RacketGeometry{}.half_thickness) * n;
          tr.max_racket_error = std::max(tr.max_racket_error, (ball - plan.hit_pos).norm());
          tr.hit_time = plan.hit_time;
        }
      }
      ++k;
    }
  }
  tr.last_phase = p->phase();
  return tr;
}

TEST(StrikePlanner, PlansEveryServedBallAndRunsTheHittingMovement) {
  const rt::SystemConfig sc;
  StrikeConfig c = sc.strike;
  c.react_after_s = 0.0;
  const kinematics::RacketIk ik(sc.world.wam, c.ik);
  int flights_with_plans = 0, hitting_movements = 0;
  for (uint64_t seed = 1; seed <= 5; ++seed) {
    auto planner = MakeConfiguredPlanner(c, sc.world.wam, sc.world.table, sc.world.racket);
    StrikePlanner& p = *planner;
    const auto flight = ServedFlight(sc.world, seed);
    const Trace tr = Feed(&p, flight, ik, 0.0);
    std::printf("seed %llu: %d plans, %d used, racket-ball error %.2e m, hitting %d, first unused plan: '%s'\n",
                static_cast<unsigned long long>(seed), tr.plans, tr.used, tr.max_racket_error, tr.saw_hitting,
                tr.first_reason);
    if (tr.used == 0) continue;
    ++flights_with_plans;
    hitting_movements += tr.saw_hitting;
    // The IK's tolerance (1e-4 m) and the normal's (1e-3 rad over the 3 cm offset).
    EXPECT_LE(tr.max_racket_error, 2e-4);
    EXPECT_GT(tr.used, 20) << "a replan at (almost) every ball state until the freeze";
  }
  EXPECT_GE(flights_with_plans, 4);
  // A late replan may still be refused as unsafe (then the arm returns instead of hitting).
  EXPECT_GE(hitting_movements, 4);
}

TEST(StrikePlanner, UnsafePlanIsRefusedAndTheArmReturns) {
  const rt::SystemConfig sc;
  StrikeConfig c = sc.strike;
  c.react_after_s = 0.0;
  // A keep-out volume that reaches behind the table end, up to 0.4 m above the surface: every
  // hitting state on the plane x = -1.7 at z ~ 1 is now inside it.
  c.plan_limits.footprint_margin = 0.45;
  c.plan_limits.racket_clearance = 0.4;
  c.plan_limits.link_clearance = 0.4;
  const kinematics::RacketIk ik(sc.world.wam, c.ik);
  auto planner = MakeConfiguredPlanner(c, sc.world.wam, sc.world.table, sc.world.racket);
    StrikePlanner& p = *planner;
  const Trace tr = Feed(&p, ServedFlight(sc.world, 1), ik, 2.0);
  EXPECT_GE(tr.plans, 1);
  EXPECT_EQ(tr.used, 0);
  EXPECT_TRUE(p.refused());
  EXPECT_FALSE(p.plan().safe);
  EXPECT_FALSE(tr.saw_hitting);
  EXPECT_EQ(tr.last_phase, Phase::kAwaiting) << PhaseName(tr.last_phase);
}

TEST(StrikePlanner, DisabledPlannerHoldsTheAwaitingPose) {
  const rt::SystemConfig sc;
  StrikeConfig c = sc.strike;
  c.enabled = false;
  const kinematics::RacketIk ik(sc.world.wam, c.ik);
  auto planner = MakeConfiguredPlanner(c, sc.world.wam, sc.world.table, sc.world.racket);
    StrikePlanner& p = *planner;
  const Trace tr = Feed(&p, ServedFlight(sc.world, 2), ik, 0.5);
  EXPECT_EQ(tr.plans, 0);
  EXPECT_EQ(tr.last_phase, Phase::kAwaiting);
  EXPECT_EQ((p.Desired(10.0).q - sc.world.wam.awaiting()).norm(), 0.0);
}

TEST(StrikePlanner, AnUnknownPolicyNameIsAConfigError) {
  // Modes are enums once loaded: a name that is none of them stops at the config's edge.
  rt::SystemConfig sc;
  try {
    common::LoadYamlString("strike:\n  policy: psychic\n", "test", &sc);
    FAIL() << "expected a ConfigError";
  } catch (const common::ConfigError& e) {
    EXPECT_STREQ(e.what(), "test: strike.policy: 'psychic' is not one of {fixed, oracle, learned}");
  }
  common::LoadYamlString("strike:\n  policy: oracle\n  pose: backhand\n", "test", &sc);
  EXPECT_EQ(sc.strike.policy, PolicyKind::kOracle);
  EXPECT_EQ(sc.strike.pose, decision::PreparationPose::kBackhand);
  EXPECT_NE(common::ToYaml(sc).find("policy: \"oracle\""), std::string::npos);
}

}  // namespace
}  // namespace ttbot::planning
