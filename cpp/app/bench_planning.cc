#include "app/bench_planning.h"

#include <memory>
#include <vector>

#include "planning/configured_parts.h"
#include "planning/strike_planner.h"
#include "rt/system_config.h"
#include "sim/opponent/opponent.h"
#include "sim/world/world.h"

namespace ttbot::bench {
namespace {

using prediction::BallSample;

/// Ball states (truth, 200 Hz) of `flights` default serves from the launcher until each ball
/// passes the robot; the arm stands still, so nothing hits them.
std::vector<std::vector<BallSample>> ServedFlights(int flights) {
  const rt::SystemConfig c;
  sim::World w(c.world, 1e-3, 7);
  w.set_serving(false);
  std::vector<std::vector<BallSample>> out;
  for (int f = 0; f < flights; ++f) {
    w.ServeNow();
    std::vector<BallSample> states;
    for (int step = 0; step < 3000 && w.ball().in_play && w.ball().state.pos.x() > -2.0; ++step) {
      if (step % 5 == 0) {
        BallSample s;
        s.t = w.time();
        s.pos = w.ball().state.pos;
        s.vel = w.ball().state.vel;
        states.push_back(s);
      }
      w.Step();
    }
    out.push_back(std::move(states));
  }
  return out;
}

/// The striking points a replan would aim at (one per flight state that has one).
struct Targets {
  std::vector<prediction::StrikingPoint> points;
};

Targets StrikingPoints(const planning::StrikeConfig& c) {
  const prediction::FlightPredictor predictor(c.prediction);
  auto pred = std::make_unique<prediction::FlightPrediction>();
  auto set = std::make_unique<prediction::StrikingPointSet>();
  prediction::VirtualPlaneSelector selector;
  Targets t;
  for (const auto& flight : ServedFlights(8))
    for (const BallSample& s : flight) {
      predictor.Predict(s, pred.get());
      prediction::BuildStrikingPointSet(*pred, c.prediction, s.t, set.get());
      prediction::StrikingPoint h;
      if (selector.Select(*set, &h)) t.points.push_back(h);
    }
  return t;
}

}  // namespace

Result BenchPrediction(double seconds) {
  const rt::SystemConfig sc;
  const auto& c = sc.strike.prediction;
  const prediction::FlightPredictor predictor(c);
  auto pred = std::make_unique<prediction::FlightPrediction>();
  auto set = std::make_unique<prediction::StrikingPointSet>();
  prediction::VirtualPlaneSelector selector;
  std::vector<BallSample> states;
  for (const auto& f : ServedFlights(4)) states.insert(states.end(), f.begin(), f.end());
  std::size_t k = 0;
  int64_t with_h = 0, calls = 0;
  Result r = Measure("prediction", seconds, [&] {
    const BallSample& s = states[k++ % states.size()];
    predictor.Predict(s, pred.get());
    prediction::BuildStrikingPointSet(*pred, c, s.t, set.get());
    prediction::StrikingPoint h;
    with_h += selector.Select(*set, &h);
    ++calls;
  });
  r.note = "predict + H + select over whole flights; " + Num(static_cast<double>(with_h) / calls) + " with a point";
  return r;
}

Result BenchHittingState(double seconds) {
  const rt::SystemConfig sc;
  const planning::RacketHittingState hitting(sc.strike.hitting, sc.world.table, sc.world.racket);
  const Targets t = StrikingPoints(sc.strike);
  planning::HittingState out;
  std::size_t k = 0;
  int64_t ok = 0, calls = 0;
  Result r = Measure("hitting_state", seconds, [&] {
    ok += hitting.Compute(t.points[k++ % t.points.size()], Eigen::Vector3d::Zero(), &out) == planning::HittingStatus::kOk;
    ++calls;
  });
  r.note = Num(static_cast<double>(ok) / calls) + " converged, " + std::to_string(t.points.size()) + " striking points";
  return r;
}

Result BenchRacketIk(double seconds) {
  const rt::SystemConfig sc;
  const planning::RacketHittingState hitting(sc.strike.hitting, sc.world.table, sc.world.racket);
  const kinematics::RacketIk ik(sc.world.wam, sc.strike.ik);
  const Targets t = StrikingPoints(sc.strike);
  std::vector<planning::HittingState> states;
  for (const auto& h : t.points) {
    planning::HittingState s;
    if (hitting.Compute(h, Eigen::Vector3d::Zero(), &s) == planning::HittingStatus::kOk) states.push_back(s);
  }
  const kinematics::JointVector rest(sc.strike.sequencer.preparation_q[1].data());
  kinematics::JointVector seed = rest;
  std::size_t k = 0;
  int64_t ok = 0, calls = 0, iterations = 0;
  // Warm start from the previous solution, as consecutive replans of one ball do.
  Result r = Measure("racket_ik", seconds, [&] {
    const planning::HittingState& s = states[k++ % states.size()];
    const kinematics::IkResult res = ik.Solve(s.racket_center, s.normal, seed, rest);
    if (res.status == kinematics::IkStatus::kOk) {
      ++ok;
      seed = res.q;
    } else {
      seed = rest;
    }
    iterations += res.iterations;
    ++calls;
  });
  r.note = Num(static_cast<double>(ok) / calls) + " converged, " + Num(static_cast<double>(iterations) / calls) +
           " iterations, warm started";
  return r;
}

Result BenchPlanCheck(double seconds) {
  const rt::SystemConfig sc;
  planning::JointState a, b;
  a.q = kinematics::JointVector(sc.strike.sequencer.preparation_q[1].data());
  b.q = a.q + kinematics::JointVector::Constant(0.3);
  b.qd = kinematics::JointVector::Constant(1.0);
  const planning::Quintic plan(a, b, 0.4);
  int64_t safe = 0;
  Result r = Measure("plan_check", seconds, [&] {
    safe += planning::CheckPlan(plan, sc.world.wam, sc.world.table, sc.world.racket, sc.strike.plan_limits).safe;
  });
  r.note = "0.4 s quintic, " + Num(sc.strike.plan_limits.sample_step * 1e3) + " ms samples";
  return r;
}

Result BenchReplan(double seconds) {
  rt::SystemConfig sc;
  sc.strike.react_after_s = 0.0;
  const auto flights = ServedFlights(6);
  auto planner = planning::MakeConfiguredPlanner(sc.strike, sc.world.wam, sc.world.table, sc.world.racket);
  std::size_t f = 0, k = 0;
  int flight_id = 1;
  int64_t plans = 0, calls = 0;
  Result r = Measure(
      "replan", seconds,
      [&] {
        plans += planner->OnBallState(flights[f][k], flight_id, nullptr);
        ++calls;
      },
      [&] {
        // Next state; a new planner (arm back at rest) for each flight, outside the timing.
        if (++k >= flights[f].size()) {
          k = 0;
          f = (f + 1) % flights.size();
          ++flight_id;
          planner = planning::MakeConfiguredPlanner(sc.strike, sc.world.wam, sc.world.table, sc.world.racket);
        }
        planner->Desired(flights[f][k].t);
      });
  // The same calls again, each timed alone, keeping only those that replanned: the figure the
  // 1 ms replan budget is about (the table's row mixes in the calls that only predict).
  std::vector<double> replans;
  for (int pass = 0; pass < 4; ++pass)
    for (const auto& flight : flights) {
      ++flight_id;
      planner = planning::MakeConfiguredPlanner(sc.strike, sc.world.wam, sc.world.table, sc.world.racket);
      for (const BallSample& s : flight) {
        planner->Desired(s.t);
        const int64_t t0 = MonotonicNowNs();
        const bool replanned = planner->OnBallState(s, flight_id, nullptr);
        const int64_t dt = MonotonicNowNs() - t0;
        if (replanned) replans.push_back(static_cast<double>(dt));
      }
    }
  Result only;
  Summarize(replans, &only);
  r.extra_json = "\"replans\": " + std::to_string(replans.size()) + ", \"replan_p50_us\": " + Num(only.p50) +
                 ", \"replan_p99_us\": " + Num(only.p99) + ", \"replan_max_us\": " + Num(only.max);
  r.note = "StrikePlanner::OnBallState at 200 Hz; " + Num(static_cast<double>(plans) / calls) +
           " of calls replan; replanning calls alone: p50 " + Num(only.p50) + " us, p99 " + Num(only.p99) + " us, max " +
           Num(only.max) + " us (n " + std::to_string(replans.size()) + ")";
  return r;
}

Result BenchOpponent(double seconds) {
  const rt::SystemConfig sc;
  sim::World w(sc.world, 1e-3, 3);
  w.set_serving(false);
  sim::Opponent op(sc.world.opponent, sc.strike.prediction, sc.strike.hitting, sc.world.table, sc.world.racket, 3);
  const sim::OpponentConfig& oc = sc.world.opponent;
  int64_t contacts = 0, strokes = 0;
  auto feed = [&] {
    models::BallState b;
    b.pos = Eigen::Vector3d(oc.feed_position.data());
    b.vel = Eigen::Vector3d(oc.feed_velocity.data());
    w.SetBall(b, sc.world.ball.nominal);
    op.Reset(w.time());
  };
  feed();
  Eigen::Vector3d c;
  Eigen::Quaterniond q;
  // One call = Opponent::Update of one 1 ms physics step, each timed alone (most calls only
  // evaluate the swing, some replan: the tail is what a physics tick pays).
  std::vector<double> ns;
  const int64_t end = MonotonicNowNs() + static_cast<int64_t>(seconds * 1e9);
  while (MonotonicNowNs() < end) {
    const int64_t t0 = MonotonicNowNs();
    op.Update(w.time(), w.dt(), w.ball(), &c, &q);
    ns.push_back(static_cast<double>(MonotonicNowNs() - t0));
    w.SetOpponentRacketTarget(c, q);
    w.Step();
    if (w.contacts(sim::Contact::kOpponentRacket) > contacts) {
      contacts = w.contacts(sim::Contact::kOpponentRacket);
      op.OnContact(w.time());
    }
    sim::OpponentStroke s;
    strokes += op.TakeStroke(&s);
    if (!w.ball().in_play || w.ball().state.pos.x() < -1.8) feed();
  }
  Result r;
  r.name = "opponent_update";
  r.timing = "call";
  r.n = static_cast<int64_t>(ns.size());
  Summarize(ns, &r);
  r.note = "per physics step over repeated feeds and strokes (" + std::to_string(strokes) + " strokes); replans every 20 ms";
  return r;
}

}  // namespace ttbot::bench
