// FlightPredictor against independent references: the straight line (g = 0, no air), the
// analytic parabola with the bounce written out in scalar form (Nakashima's rolling/sliding
// split), the world's truth simulator (swept contacts, 0.1 ms steps) with the same nominal
// coefficients, the stop reasons and validity flags, and no allocation in Predict.
#include "prediction/flight_predictor.h"

#include <gtest/gtest.h>

#include "support/allocation_counter.h"

#include <algorithm>
#include <atomic>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <memory>
#include <new>
#include <vector>

#include "sim/world/ball_simulator.h"


namespace ttbot::prediction {
namespace {

using Stop = FlightPrediction::Stop;

BallSample Ball(double t, Eigen::Vector3d pos, Eigen::Vector3d vel,
                Eigen::Vector3d spin = Eigen::Vector3d::Zero()) {
  return BallSample{t, pos, vel, spin};
}

std::unique_ptr<FlightPrediction> NewPrediction() { return std::make_unique<FlightPrediction>(); }

// Serves from the opponent's end towards the robot: some bounce on the opponent's half first,
// all once on the robot's half, then cross x = −1.7 (checked below against the truth).
struct Serve {
  Eigen::Vector3d pos, vel, spin;
};
std::vector<Serve> RealisticServes() {
  return {
      {{1.2, 0.1, 1.10}, {-5.5, -0.2, 0.8}, {0, 0, 0}},          // no spin
      {{1.2, 0.1, 1.15}, {-6.0, -0.3, 0.3}, {0, -80, 0}},        // backspin
      {{1.2, -0.2, 1.2}, {-7.0, 0.4, -0.5}, {0, 100, 0}},        // topspin
      {{1.2, 0.0, 1.1}, {-6.5, 0.0, 0.3}, {0, 0, 60}},           // sidespin
      {{1.25, 0.3, 1.15}, {-8.0, -0.5, -0.8}, {0, 150, 30}},     // fast topspin + side
      {{1.2, 0.1, 1.00}, {-5.0, 0.0, -2.0}, {0, 0, 0}},          // bounces on both halves
      {{1.2, 0.1, 1.00}, {-6.0, 0.2, -2.5}, {0, -100, 0}},       // both halves, backspin
      {{1.2, -0.3, 1.00}, {-5.5, 0.3, -2.0}, {20, 120, -40}},    // both halves, mixed spin
  };
}

// Without drag the serves fly longer: these clear the net and bounce once on the robot's half
// on the parabola (spin still enters the bounce).
std::vector<Serve> DragFreeServes() {
  return {
      {{1.2, 0.1, 1.10}, {-5.5, -0.2, 0.8}, {0, 0, 0}},
      {{1.2, 0.1, 1.15}, {-6.0, -0.3, 0.3}, {0, -80, 0}},
      {{1.2, -0.2, 1.2}, {-7.0, 0.4, -0.5}, {0, 100, 0}},
      {{1.2, 0.0, 1.1}, {-6.5, 0.0, 0.3}, {0, 0, 60}},
      {{1.2, 0.1, 1.00}, {-5.0, 0.0, -2.0}, {0, 0, 0}},
      {{1.2, -0.3, 1.00}, {-5.0, 0.3, -1.8}, {20, 120, -40}},
      {{1.2, 0.2, 1.00}, {-4.5, -0.2, -1.5}, {0, 0, 0}},
      {{1.2, -0.1, 1.10}, {-5.0, 0.2, 0.5}, {0, 0, 0}},
  };
}

// ---------------------------------------------------------------------------------------------
// Straight line: with g = 0 and no air, RK4 is exact, so samples and the plane crossing are
// exact to rounding.

PredictionConfig StraightLineConfig() {
  PredictionConfig c;
  c.ball.gravity = 0.0;
  c.ball.k_drag = 0.0;
  c.ball.k_magnus = 0.0;
  return c;
}

TEST(FlightPredictorTest, StraightLineCrossingIsExact) {
  const PredictionConfig c = StraightLineConfig();
  FlightPredictor predictor(c);
  auto p = NewPrediction();
  const double t0 = 3.25;
  for (const Eigen::Vector3d& v : {Eigen::Vector3d(-5.0, 0.3, 0.1), Eigen::Vector3d(-7.3, -0.6, 0.0),
                                   Eigen::Vector3d(-2.1, 0.05, 0.02)}) {
    const Eigen::Vector3d p0(1.0, 0.1, 1.2);
    predictor.Predict(Ball(t0, p0, v), p.get());
    const double t_star = (c.hitting_plane_x - p0.x()) / v.x();
    ASSERT_TRUE(p->crossed_plane);
    EXPECT_NEAR(p->crossing.t, t0 + t_star, 1e-12);
    EXPECT_NEAR((p->crossing.pos - (p0 + t_star * v)).norm(), 0.0, 1e-12);
    EXPECT_NEAR(p->crossing.pos.x(), c.hitting_plane_x, 1e-12);
    EXPECT_EQ(p->crossing.vel, v);
    // The crossing lies between crossing_sample and the next sample.
    ASSERT_GE(p->crossing_sample, 0);
    ASSERT_LT(p->crossing_sample + 1, p->n_samples);
    EXPECT_GT(p->samples[p->crossing_sample].pos.x(), c.hitting_plane_x);
    EXPECT_LE(p->samples[p->crossing_sample + 1].pos.x(), c.hitting_plane_x);
    // Samples on the grid, on the line.
    for (int i = 0; i < p->n_samples; ++i) {
      EXPECT_DOUBLE_EQ(p->samples[i].t, t0 + i * c.dt);
      EXPECT_NEAR((p->samples[i].pos - (p0 + i * c.dt * v)).norm(), 0.0, 1e-12) << i;
    }
    EXPECT_EQ(p->n_bounces, 0);
    EXPECT_TRUE(p->towards_robot);
    EXPECT_FALSE(p->valid);  // no bounce on the robot's half
    EXPECT_EQ(p->stop, Stop::kPassed);
    // Stops at the first sample beyond the plane and the workspace.
    const double passed_x = std::min(c.hitting_plane_x, c.workspace.MinX());
    EXPECT_LT(p->samples[p->n_samples - 1].pos.x(), passed_x);
    EXPECT_GE(p->samples[p->n_samples - 2].pos.x(), passed_x);
  }
}

// ---------------------------------------------------------------------------------------------
// Parabola: no drag, no Magnus. Free flight p(t) = p0 + v0 t − g t²/2 e_z is reproduced exactly
// by RK4, bounces come from the quadratic, and the impulse is written out here in scalar form.

struct Bounced {
  Eigen::Vector3d vel, spin;
  bool rolling;
};

// Table bounce (normal +z, static) of a thin shell, I = 2/3 m r². Contact-point slip
// u_t = (v_x − r ω_y, v_y + r ω_x); normal impulse per mass (1 + e)|v_z|. Rolling when the
// impulse (2/5) |u_t| that stops the slip is within μ (1 + e)|v_z|, else sliding at μ.
Bounced ReferenceBounce(const Eigen::Vector3d& v, const Eigen::Vector3d& w, double e, double mu, double r) {
  const double ux = v.x() - r * w.y(), uy = v.y() + r * w.x();
  const double slip = std::hypot(ux, uy);
  const double jn = (1.0 + e) * -v.z();
  double dvx = -0.4 * ux, dvy = -0.4 * uy;
  bool rolling = true;
  if (0.4 * slip > mu * jn) {
    dvx = -mu * jn * ux / slip;
    dvy = -mu * jn * uy / slip;
    rolling = false;
  }
  Bounced b;
  b.vel = {v.x() + dvx, v.y() + dvy, -e * v.z()};
  // Δω = (−r e_z) × Δv m / I.
  b.spin = {w.x() + 1.5 * dvy / r, w.y() - 1.5 * dvx / r, w.z()};
  b.rolling = rolling;
  return b;
}

struct AnalyticEvent {
  double t;
  Eigen::Vector3d pos, vel_in, vel_out, spin_out;
  bool rolling;
};

// Follows the parabola from `s` through table bounces until the plane x = x_h is crossed.
// Returns the bounces and fills the crossing.
std::vector<AnalyticEvent> AnalyticFlight(const PredictionConfig& c, BallSample s, BallSample* crossing) {
  const double g = c.ball.gravity, top = c.table.height + c.ball.radius;
  std::vector<AnalyticEvent> events;
  for (int k = 0; k < 10; ++k) {
    // z(τ) = top: −g/2 τ² + v_z τ + (z0 − top) = 0, the later root.
    const double dz = s.pos.z() - top;
    const double tb = (s.vel.z() + std::sqrt(s.vel.z() * s.vel.z() + 2.0 * g * dz)) / g;
    const double tx = (c.hitting_plane_x - s.pos.x()) / s.vel.x();
    auto at = [&](double tau) {
      return Eigen::Vector3d(s.pos + tau * s.vel - 0.5 * g * tau * tau * Eigen::Vector3d::UnitZ());
    };
    const Eigen::Vector3d pb = at(tb);
    const bool on_table = std::abs(pb.x()) <= c.table.half_length() && std::abs(pb.y()) <= c.table.half_width();
    if (tx > 0.0 && (tx < tb || !on_table)) {
      crossing->t = s.t + tx;
      crossing->pos = at(tx);
      crossing->vel = s.vel - g * tx * Eigen::Vector3d::UnitZ();
      crossing->spin = s.spin;
      return events;
    }
    const Eigen::Vector3d vin = s.vel - g * tb * Eigen::Vector3d::UnitZ();
    const Bounced b = ReferenceBounce(vin, s.spin, c.ball.table_restitution, c.ball.table_friction, c.ball.radius);
    events.push_back({s.t + tb, pb, vin, b.vel, b.spin, b.rolling});
    s = BallSample{s.t + tb, pb, b.vel, b.spin};
  }
  ADD_FAILURE() << "no crossing";
  return events;
}

PredictionConfig ParabolaConfig() {
  PredictionConfig c;
  c.ball.k_drag = 0.0;
  c.use_magnus = false;  // the bounce gives spin; without Magnus it does not bend the path
  return c;
}

TEST(FlightPredictorTest, ParabolaBouncesAndCrossingMatchAnalytic) {
  const PredictionConfig c = ParabolaConfig();
  FlightPredictor predictor(c);
  auto p = NewPrediction();
  int n_rolling = 0, n_sliding = 0;
  for (const Serve& serve : DragFreeServes()) {
    SCOPED_TRACE(testing::Message() << "serve " << serve.pos.transpose() << " | " << serve.vel.transpose());
    const BallSample start = Ball(0.5, serve.pos, serve.vel, serve.spin);
    BallSample crossing;
    const std::vector<AnalyticEvent> ref = AnalyticFlight(c, start, &crossing);
    predictor.Predict(start, p.get());
    ASSERT_TRUE(p->crossed_plane);
    ASSERT_EQ(p->n_bounces, static_cast<int>(ref.size()));
    for (int k = 0; k < p->n_bounces; ++k) {
      const TableBounce& b = p->bounces[k];
      EXPECT_NEAR(b.in.t, ref[k].t, 1e-10) << k;
      EXPECT_NEAR((b.in.pos - ref[k].pos).norm(), 0.0, 1e-10) << k;
      EXPECT_EQ(b.out.pos, b.in.pos);
      EXPECT_EQ(b.out.t, b.in.t);
      EXPECT_NEAR((b.in.vel - ref[k].vel_in).norm(), 0.0, 1e-9) << k;
      EXPECT_NEAR((b.out.vel - ref[k].vel_out).norm(), 0.0, 1e-9) << k;
      EXPECT_NEAR((b.out.spin - ref[k].spin_out).norm(), 0.0, 1e-6) << k;
      EXPECT_EQ(b.robot_half, ref[k].pos.x() < 0.0);
      // next_sample is the first sample after the bounce.
      EXPECT_GE(p->samples[b.next_sample].t, b.in.t);
      EXPECT_LT(p->samples[b.next_sample - 1].t, b.in.t);
      (ref[k].rolling ? n_rolling : n_sliding)++;
    }
    EXPECT_NEAR(p->crossing.t, crossing.t, 1e-10);
    EXPECT_NEAR((p->crossing.pos - crossing.pos).norm(), 0.0, 1e-10);
    EXPECT_NEAR((p->crossing.vel - crossing.vel).norm(), 0.0, 1e-9);
    EXPECT_TRUE(p->valid);
    ASSERT_GE(p->robot_bounce, 0);
    EXPECT_TRUE(p->bounces[p->robot_bounce].robot_half);
    EXPECT_EQ(p->robot_bounce, p->n_bounces - 1);
  }
  EXPECT_GT(n_sliding, 0);
  (void)n_rolling;  // serves slide; the rolling case is covered below
}

// Steep, slow drops on the table: the rolling branch of the impulse, with and without spin.
TEST(FlightPredictorTest, ParabolaRollingBounceMatchesAnalytic) {
  const PredictionConfig c = ParabolaConfig();
  FlightPredictor predictor(c);
  auto p = NewPrediction();
  for (const Serve& s : std::vector<Serve>{{{-0.5, 0.2, 1.1}, {-0.8, 0.1, -1.0}, {0, 0, 0}},
                                           {{-0.3, -0.2, 1.0}, {-1.2, 0.0, -0.5}, {0, 30, 0}},
                                           {{0.4, 0.0, 1.0}, {0.6, -0.3, -0.2}, {-20, 0, 5}}}) {
    predictor.Predict(Ball(0.0, s.pos, s.vel, s.spin), p.get());
    ASSERT_GE(p->n_bounces, 1);
    const double g = c.ball.gravity, dz = s.pos.z() - c.table.height - c.ball.radius;
    const double tb = (s.vel.z() + std::sqrt(s.vel.z() * s.vel.z() + 2 * g * dz)) / g;
    const Eigen::Vector3d vin = s.vel - g * tb * Eigen::Vector3d::UnitZ();
    const Bounced ref = ReferenceBounce(vin, s.spin, c.ball.table_restitution, c.ball.table_friction, c.ball.radius);
    EXPECT_TRUE(ref.rolling);
    EXPECT_NEAR(p->bounces[0].in.t, tb, 1e-10);
    EXPECT_NEAR((p->bounces[0].out.vel - ref.vel).norm(), 0.0, 1e-9);
    EXPECT_NEAR((p->bounces[0].out.spin - ref.spin).norm(), 0.0, 1e-6);
    // Rolling: the contact point leaves without slip.
    const Eigen::Vector3d& vo = p->bounces[0].out.vel;
    const Eigen::Vector3d& wo = p->bounces[0].out.spin;
    EXPECT_NEAR(vo.x() - c.ball.radius * wo.y(), 0.0, 1e-9);
    EXPECT_NEAR(vo.y() + c.ball.radius * wo.x(), 0.0, 1e-9);
  }
}

// A bounce at (or within rounding of) the end of a sample interval leaves a zero or tiny rest of
// the interval that starts on the table, moving up: that is no second contact. On a straight
// line the impact instant is chosen to fall on the grid.
TEST(FlightPredictorTest, BounceOnTheGridIsOneBounce) {
  const PredictionConfig c = StraightLineConfig();
  FlightPredictor predictor(c);
  auto p = NewPrediction();
  const double top = c.table.height + c.ball.radius;
  int n_cases = 0;
  for (double v : {0.7, 1.0, 2.9, 3.3, 4.1, 5.0, 6.3}) {
    for (int k = 1; k <= 40; ++k) {
      const BallSample start = Ball(0.0, {-0.5, 0.1, top + v * k * c.dt}, {-0.3, 0.0, -v});
      predictor.Predict(start, p.get());
      ASSERT_EQ(p->n_bounces, 1) << "v " << v << " k " << k << " stop " << StopName(p->stop);
      EXPECT_EQ(p->stop, Stop::kHorizon);
      EXPECT_NEAR(p->bounces[0].in.t, k * c.dt, 1e-12);
      EXPECT_NEAR(p->bounces[0].out.vel.z(), c.ball.table_restitution * v, 1e-12);
      ++n_cases;
    }
  }
  EXPECT_EQ(n_cases, 280);
}

// ---------------------------------------------------------------------------------------------
// Full model (drag, Magnus, bounce) against the truth simulator run with the same nominal
// coefficients at a 20× finer step; its crossing of the plane is found on the cubic Hermite
// between the bracketing truth states (error O(h⁴), far below the tolerance).

struct TruthRun {
  std::vector<double> bounce_t;
  std::vector<Eigen::Vector3d> bounce_pos;
  double cross_t = NAN;
  Eigen::Vector3d cross_pos = Eigen::Vector3d::Constant(NAN);
};

TruthRun RunTruth(const PredictionConfig& c, const BallSample& start, double h = 1e-4) {
  sim::BallSimulator sim(c.table, models::RacketGeometry{});
  sim.SetCoefficients(c.ball);
  sim.Reset(models::BallState{start.pos, start.vel, start.spin});
  TruthRun run;
  const double x_h = c.hitting_plane_x;
  for (int k = 0; k < static_cast<int>(2.0 / h); ++k) {
    const models::BallState a = sim.state();
    sim::ContactEvent ev[4];
    const int n = sim.Step(h, nullptr, 0, ev, 4);
    const models::BallState b = sim.state();
    const double t_k = start.t + k * h;
    for (int j = 0; j < n; ++j) {
      EXPECT_EQ(ev[j].kind, sim::ContactEvent::kTable);
      run.bounce_t.push_back(t_k + ev[j].time_in_step);
      run.bounce_pos.push_back(ev[j].pos);
    }
    if (a.pos.x() > x_h && b.pos.x() <= x_h) {
      EXPECT_EQ(n, 0) << "contact in the crossing step";
      auto hermite = [&](double s) {
        const double s2 = s * s, s3 = s2 * s;
        return Eigen::Vector3d((2 * s3 - 3 * s2 + 1) * a.pos + (s3 - 2 * s2 + s) * h * a.vel +
                               (-2 * s3 + 3 * s2) * b.pos + (s3 - s2) * h * b.vel);
      };
      double lo = 0.0, hi = 1.0;
      for (int it = 0; it < 60; ++it) {
        const double mid = 0.5 * (lo + hi);
        (hermite(mid).x() > x_h ? lo : hi) = mid;
      }
      run.cross_t = t_k + 0.5 * (lo + hi) * h;
      run.cross_pos = hermite(0.5 * (lo + hi));
      return run;
    }
  }
  ADD_FAILURE() << "truth never crossed the plane";
  return run;
}

TEST(FlightPredictorTest, FullModelMatchesTruthSimulator) {
  const PredictionConfig c;  // nominal drag, Magnus and bounce
  FlightPredictor predictor(c);
  auto p = NewPrediction();
  double worst_pos = 0.0, worst_t = 0.0;
  for (const Serve& serve : RealisticServes()) {
    SCOPED_TRACE(testing::Message() << "serve " << serve.pos.transpose() << " | " << serve.vel.transpose());
    const BallSample start = Ball(10.0, serve.pos, serve.vel, serve.spin);
    predictor.Predict(start, p.get());
    const TruthRun truth = RunTruth(c, start);
    ASSERT_TRUE(p->valid);
    ASSERT_TRUE(p->crossed_plane);
    ASSERT_EQ(p->n_bounces, static_cast<int>(truth.bounce_t.size()));
    for (int k = 0; k < p->n_bounces; ++k) {
      EXPECT_NEAR(p->bounces[k].in.t, truth.bounce_t[k], 1e-6) << k;
      EXPECT_NEAR((p->bounces[k].in.pos - truth.bounce_pos[k]).norm(), 0.0, 1e-5) << k;
    }
    const double dp = (p->crossing.pos - truth.cross_pos).norm();
    const double dt = std::abs(p->crossing.t - truth.cross_t);
    EXPECT_LE(dp, 1e-3);
    EXPECT_LE(dt, 1e-4);
    worst_pos = std::max(worst_pos, dp);
    worst_t = std::max(worst_t, dt);
  }
  std::printf("[ accuracy ] full model vs truth over %zu serves: crossing |dp| <= %.3g m, |dt| <= %.3g s\n",
              RealisticServes().size(), worst_pos, worst_t);
  RecordProperty("worst_crossing_position_error_m", std::to_string(worst_pos));
  RecordProperty("worst_crossing_time_error_s", std::to_string(worst_t));
}

// More RK4 substeps change the crossing by no more than the integration error: the 2 ms grid is
// already converged.
TEST(FlightPredictorTest, SubstepsConverge) {
  PredictionConfig c;
  FlightPredictor coarse(c);
  c.substeps = 8;
  FlightPredictor fine(c);
  auto a = NewPrediction(), b = NewPrediction();
  for (const Serve& serve : RealisticServes()) {
    const BallSample start = Ball(0.0, serve.pos, serve.vel, serve.spin);
    coarse.Predict(start, a.get());
    fine.Predict(start, b.get());
    ASSERT_TRUE(a->crossed_plane && b->crossed_plane);
    EXPECT_NEAR((a->crossing.pos - b->crossing.pos).norm(), 0.0, 1e-8);
    EXPECT_NEAR(a->crossing.t, b->crossing.t, 1e-9);
  }
}

// ---------------------------------------------------------------------------------------------
// Stops and validity.

TEST(FlightPredictorTest, BallMovingAwayIsNotValid) {
  FlightPredictor predictor(PredictionConfig{});
  auto p = NewPrediction();
  predictor.Predict(Ball(0.0, {-1.0, 0.0, 1.0}, {5.0, 0.0, 1.0}), p.get());
  EXPECT_FALSE(p->towards_robot);
  EXPECT_FALSE(p->crossed_plane);
  EXPECT_FALSE(p->valid);
  // Still towards the robot but started beyond the plane: no crossing, not valid.
  predictor.Predict(Ball(0.0, {-1.75, 0.0, 1.0}, {-3.0, 0.0, 0.0}), p.get());
  EXPECT_TRUE(p->towards_robot);
  EXPECT_FALSE(p->crossed_plane);
  EXPECT_FALSE(p->valid);
}

TEST(FlightPredictorTest, BallIntoTheNetStopsThere) {
  const PredictionConfig c;
  FlightPredictor predictor(c);
  auto p = NewPrediction();
  predictor.Predict(Ball(0.0, {1.2, 0.1, 0.95}, {-6.0, 0.0, 0.0}), p.get());
  EXPECT_EQ(p->stop, Stop::kNet);
  EXPECT_STREQ(StopName(p->stop), "net");
  EXPECT_FALSE(p->valid);
  EXPECT_FALSE(p->crossed_plane);
  // Samples end at the last one before the net: within one interval (≤ 6 m/s · 2 ms) of x = 0.
  for (int i = 0; i < p->n_samples; ++i) EXPECT_GT(p->samples[i].pos.x(), 0.0) << i;
  EXPECT_LT(p->samples[p->n_samples - 1].pos.x(), 6.0 * c.dt);
  // A ball that clears the net is not stopped.
  predictor.Predict(Ball(0.0, {1.2, 0.1, 1.10}, {-5.5, -0.2, 0.8}), p.get());
  EXPECT_NE(p->stop, Stop::kNet);
  // Beside the net (beyond its overhang) it passes.
  predictor.Predict(Ball(0.0, {1.2, 1.05, 0.95}, {-6.0, 0.0, 0.0}), p.get());
  EXPECT_NE(p->stop, Stop::kNet);
}

TEST(FlightPredictorTest, BallBesideTheTableHitsTheFloor) {
  const PredictionConfig c;
  FlightPredictor predictor(c);
  auto p = NewPrediction();
  predictor.Predict(Ball(0.0, {-1.0, 1.0, 1.0}, {-0.5, 0.0, 0.0}), p.get());
  EXPECT_EQ(p->stop, Stop::kFloor);
  EXPECT_EQ(p->n_bounces, 0);
  EXPECT_FALSE(p->valid);
  EXPECT_LT(p->samples[p->n_samples - 1].pos.z(), c.ball.radius);
  EXPECT_GE(p->samples[p->n_samples - 2].pos.z(), c.ball.radius);
  // Free fall from 1 m to z = r takes sqrt(2 · 0.98 / g) ≈ 0.447 s; drag makes it longer.
  EXPECT_GE(p->samples[p->n_samples - 1].t, 0.447);
  EXPECT_LE(p->samples[p->n_samples - 1].t, 0.48);
}

TEST(FlightPredictorTest, HorizonBoundsTheSamples) {
  PredictionConfig c;
  c.horizon = 0.1;
  FlightPredictor predictor(c);
  auto p = NewPrediction();
  predictor.Predict(Ball(2.0, {1.2, 0.1, 1.10}, {-5.5, -0.2, 0.8}), p.get());
  EXPECT_EQ(p->stop, Stop::kHorizon);
  EXPECT_EQ(p->n_samples, 51);
  EXPECT_DOUBLE_EQ(p->samples[p->n_samples - 1].t, 2.1);
  EXPECT_FALSE(p->valid);
  // The default horizon fits a serve.
  c.horizon = 1.5;
  FlightPredictor full(c);
  full.Predict(Ball(2.0, {1.2, 0.1, 1.10}, {-5.5, -0.2, 0.8}), p.get());
  EXPECT_EQ(p->stop, Stop::kPassed);
  EXPECT_TRUE(p->valid);
}

TEST(FlightPredictorTest, BouncingInPlaceStopsAfterMaxBounces) {
  FlightPredictor predictor(PredictionConfig{});
  auto p = NewPrediction();
  predictor.Predict(Ball(0.0, {-0.5, 0.0, 1.0}, {0.0, 0.0, 0.0}), p.get());
  EXPECT_EQ(p->stop, Stop::kTooManyBounces);
  EXPECT_EQ(p->n_bounces, FlightPrediction::kMaxBounces);
  for (int k = 1; k < p->n_bounces; ++k) EXPECT_GT(p->bounces[k].in.t, p->bounces[k - 1].in.t);
  EXPECT_FALSE(p->valid);
}

// Two bounces on the robot's half before the plane: not an incoming ball to strike.
TEST(FlightPredictorTest, TwoRobotHalfBouncesAreNotValid) {
  FlightPredictor predictor(PredictionConfig{});
  auto p = NewPrediction();
  predictor.Predict(Ball(0.0, {-0.2, 0.0, 1.0}, {-2.5, 0.0, 0.0}), p.get());
  int robot_half = 0;
  for (int k = 0; k < p->n_bounces; ++k) robot_half += p->bounces[k].robot_half;
  ASSERT_GE(robot_half, 2);
  ASSERT_TRUE(p->crossed_plane);
  EXPECT_EQ(p->robot_bounce, 0);
  EXPECT_FALSE(p->valid);
}

TEST(FlightPredictorTest, ConfigCheckRejectsTooLongHorizon) {
  PredictionConfig c;
  c.dt = 0.001;
  c.horizon = 2.5;  // 2500 samples > kMaxSamples
  EXPECT_THROW(FlightPredictor{c}, std::invalid_argument);
  c.horizon = (FlightPrediction::kMaxSamples - 1) * c.dt;
  EXPECT_NO_THROW(FlightPredictor{c});
  c = PredictionConfig{};
  c.workspace.box_min[2] = 2.0;
  EXPECT_THROW(FlightPredictor{c}, std::invalid_argument);
}

TEST(FlightPredictorTest, PredictDoesNotAllocate) {
  FlightPredictor predictor(PredictionConfig{});
  auto p = NewPrediction();
  const std::vector<Serve> serves = RealisticServes();
  const long before = ttbot::test_support::Allocations();
  for (const Serve& s : serves) predictor.Predict(Ball(0.0, s.pos, s.vel, s.spin), p.get());
  predictor.Predict(Ball(0.0, {1.2, 0.1, 0.95}, {-6.0, 0.0, 0.0}), p.get());  // net
  predictor.Predict(Ball(0.0, {-0.5, 0.0, 1.0}, {0.0, 0.0, 0.0}), p.get());   // bounces
  EXPECT_EQ(ttbot::test_support::Allocations() - before, 0);
  // The counter does count.
  auto probe = std::make_unique<double>(1.0);
  EXPECT_GT(ttbot::test_support::Allocations() - before, 0);
}

}  // namespace
}  // namespace ttbot::prediction
