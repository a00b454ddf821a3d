// The simulated opponent in the world: without noise its ball crosses the robot's hitting plane
// where it aimed (the world's own contact and flight physics decide, not the opponent's model),
// its swing is continuous, and its cues converge on the target only near contact.
#include "sim/opponent/opponent.h"

#include <gtest/gtest.h>

#include <cstdio>
#include <vector>

#include "rt/system_config.h"

namespace ttbot::sim {
namespace {

struct Outcome {
  bool contact = false;
  OpponentStroke stroke;
  bool crossed = false;
  Eigen::Vector3d crossing = Eigen::Vector3d::Zero();
  double max_jump = 0.0;  // largest racket-centre change in one 1 ms step [m]
  Eigen::Vector3d lo = Eigen::Vector3d::Constant(1e9), hi = Eigen::Vector3d::Constant(-1e9);  // racket centre
};

sim::PlayerProfile Noiseless(sim::PlayerProfile p) {
  p.timing_sigma = 0.0;
  p.velocity_noise = 0.0;
  p.normal_noise_deg = 0.0;
  p.late_change_probability = 0.0;
  return p;
}

// Feeds one ball to the opponent (nominal coefficients) and plays until its stroke is over.
Outcome PlayOne(const rt::SystemConfig& sc, const sim::OpponentConfig& oc, uint64_t seed, double feed_y) {
  sim::WorldConfig wc = sc.world;
  sim::World w(wc, 1e-3, seed);
  w.set_serving(false);
  Opponent op(oc, sc.strike.prediction, sc.strike.hitting, wc.table, wc.racket, seed);
  models::BallState feed;
  feed.pos = Eigen::Vector3d(oc.feed_position.data());
  feed.pos.y() = feed_y;
  feed.vel = Eigen::Vector3d(oc.feed_velocity.data());
  w.SetBall(feed, wc.ball.nominal);
  Outcome out;
  Eigen::Vector3d prev = Eigen::Vector3d(oc.ready_position.data());
  int64_t contacts = w.contacts(sim::Contact::kOpponentRacket);
  for (int step = 0; step < 3000; ++step) {
    Eigen::Vector3d c;
    Eigen::Quaterniond q;
    op.Update(w.time(), w.dt(), w.ball(), &c, &q);
    out.max_jump = std::max(out.max_jump, (c - prev).norm());
    out.lo = out.lo.cwiseMin(c);
    out.hi = out.hi.cwiseMax(c);
    prev = c;
    w.SetOpponentRacketTarget(c, q);
    w.Step();
    if (w.contacts(sim::Contact::kOpponentRacket) > contacts) {
      contacts = w.contacts(sim::Contact::kOpponentRacket);
      op.OnContact(w.time());
      out.contact = true;
      double t;
      Eigen::Vector3d pos, vel;
      out.crossed = w.TruthPlaneCrossing(sc.strike.prediction.hitting_plane_x, 2.0, &t, &pos, &vel);
      out.crossing = pos;
      if (!out.crossed)
        std::printf("phase %d at t %.3f; racket c (%.3f %.3f %.3f)\n", static_cast<int>(op.phase()), w.time(),
                    w.opponent_racket().center.x(), w.opponent_racket().center.y(), w.opponent_racket().center.z());
      if (!out.crossed)
        std::printf("no crossing: ball (%.3f %.3f %.3f) v (%.3f %.3f %.3f) racket v (%.2f %.2f %.2f) n (%.2f %.2f %.2f)\n",
                    w.ball().state.pos.x(), w.ball().state.pos.y(), w.ball().state.pos.z(), w.ball().state.vel.x(),
                    w.ball().state.vel.y(), w.ball().state.vel.z(), w.opponent_racket().velocity.x(),
                    w.opponent_racket().velocity.y(), w.opponent_racket().velocity.z(), w.opponent_racket().normal.x(),
                    w.opponent_racket().normal.y(), w.opponent_racket().normal.z());
    }
    if (op.TakeStroke(&out.stroke)) break;
  }
  return out;
}

TEST(Opponent, NoiselessBallCrossesTheRobotPlaneWhereItAimed) {
  const rt::SystemConfig sc;
  sim::OpponentConfig oc = sc.world.opponent;
  oc.ball_position_sigma = oc.ball_velocity_sigma = 0.0;
  for (auto& p : oc.profiles) p = Noiseless(p);
  double worst = 0.0;
  int n = 0;
  for (uint64_t seed = 1; seed <= 12; ++seed) {
    const Outcome o = PlayOne(sc, oc, seed, -0.15 + 0.025 * static_cast<double>(seed));
    ASSERT_TRUE(o.contact) << "seed " << seed;
    ASSERT_TRUE(o.stroke.hit);
    ASSERT_TRUE(o.crossed) << "seed " << seed;
    const double err = std::hypot(o.crossing.y() - o.stroke.target.x(), o.crossing.z() - o.stroke.target.y());
    std::printf("seed %2llu: target (%+.3f, %.3f) crossing (%+.3f, %.3f) error %.1f mm, max step %.1f mm\n",
                static_cast<unsigned long long>(seed), o.stroke.target.x(), o.stroke.target.y(), o.crossing.y(),
                o.crossing.z(), 1e3 * err, 1e3 * o.max_jump);
    worst = std::max(worst, err);
    EXPECT_LT(o.max_jump, 0.02);  // ≤ 20 m/s between 1 ms steps: no teleporting racket
    // A human's reach behind its end of the table.
    EXPECT_GE(o.lo.x(), 1.4);
    EXPECT_LE(o.hi.x(), 2.4);
    EXPECT_LE(std::max(-o.lo.y(), o.hi.y()), 0.9);
    EXPECT_GE(o.lo.z(), 0.6);
    EXPECT_LE(o.hi.z(), 1.6);
    ++n;
  }
  EXPECT_EQ(n, 12);
  EXPECT_LE(worst, 0.005);
}

// A late change of mind during the forward swing: the stroke says so, the final target differs
// from the first, and the ball (no other noise) goes to the final one.
TEST(Opponent, LateChangeSendsTheBallToTheNewTarget) {
  const rt::SystemConfig sc;
  sim::OpponentConfig oc = sc.world.opponent;
  oc.ball_position_sigma = oc.ball_velocity_sigma = 0.0;
  for (auto& p : oc.profiles) {
    p = Noiseless(p);
    p.late_change_probability = 1.0;
  }
  int changed = 0, flagged = 0;
  double worst = 0.0;
  for (uint64_t seed = 1; seed <= 8; ++seed) {
    const Outcome o = PlayOne(sc, oc, seed, 0.0);
    ASSERT_TRUE(o.contact && o.crossed) << "seed " << seed;
    if (o.stroke.late_change) {
      ++flagged;
      EXPECT_GT(o.stroke.change_t, o.stroke.forward_t);
      EXPECT_LT(o.stroke.change_t, o.stroke.contact_t);
      changed += (o.stroke.target - o.stroke.first_target).norm() > 0.05;
    } else {
      // A change whose new target could not be aimed is no change: the first target stands.
      EXPECT_EQ(o.stroke.target, o.stroke.first_target);
    }
    worst = std::max(worst, std::hypot(o.crossing.y() - o.stroke.target.x(), o.crossing.z() - o.stroke.target.y()));
  }
  std::printf("late changes: %d of 8 flagged, %d moved the target by > 5 cm; worst error to the final target %.1f mm\n",
              flagged, changed, 1e3 * worst);
  EXPECT_GE(flagged, 5);
  EXPECT_GE(changed, 3);  // the new target is drawn from the same profile: it may land close to the first
  EXPECT_LE(worst, 0.015);
}

}  // namespace
}  // namespace ttbot::sim
