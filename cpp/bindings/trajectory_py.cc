// Python view of joint plans and their checks (cpp/planning/quintic.h, plan_checks.h) and of the
// stroke judge (cpp/world/stroke_judge.h); the documentation lives there. Configs cross as
// None, a dict or YAML text merged over the defaults with the loader's checks (one field list:
// the Serialize visitors) and come back as dicts.
#include <pybind11/eigen.h>
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <optional>
#include <string>

#include "bindings/py_archive.h"
#include "common/yaml_archive.h"
#include "planning/plan_checks.h"
#include "planning/quintic.h"
#include "sim/world/stroke_judge.h"

namespace py = pybind11;

namespace ttbot::bindings {
namespace {

using kinematics::JointVector;
using planning::JointState;
using planning::Quintic;

JointState MakeState(const JointVector& q, const std::optional<JointVector>& qd, const std::optional<JointVector>& qdd) {
  JointState s;
  s.q = q;
  if (qd) s.qd = *qd;
  if (qdd) s.qdd = *qdd;
  return s;
}

// (q, qd, qdd), each (N, 7), at the times t (N,).
py::tuple EvaluateMany(const Quintic& plan, const py::array_t<double, py::array::c_style | py::array::forcecast>& t) {
  if (t.ndim() > 1) throw py::value_error("evaluate: t must be a scalar or a 1-d array");
  const py::ssize_t n = t.size();
  py::array_t<double> q({n, py::ssize_t{Quintic::kDof}}), qd({n, py::ssize_t{Quintic::kDof}}),
      qdd({n, py::ssize_t{Quintic::kDof}});
  const double* ts = t.data();
  double *pq = q.mutable_data(), *pqd = qd.mutable_data(), *pqdd = qdd.mutable_data();
  {
    py::gil_scoped_release release;
    JointVector a, b, c;
    for (py::ssize_t i = 0; i < n; ++i) {
      plan.Evaluate(ts[i], &a, &b, &c);
      for (int j = 0; j < Quintic::kDof; ++j)
        pq[i * Quintic::kDof + j] = a[j], pqd[i * Quintic::kDof + j] = b[j], pqdd[i * Quintic::kDof + j] = c[j];
    }
  }
  return py::make_tuple(q, qd, qdd);
}

py::dict PeaksDict(const planning::QuinticPeaks& p) {
  py::dict d;
  d["velocity"] = p.velocity;
  d["velocity_time"] = p.velocity_time;
  d["acceleration"] = p.acceleration;
  d["acceleration_time"] = p.acceleration_time;
  return d;
}

py::dict CheckDict(const planning::PlanCheck& c) {
  py::dict d;
  d["feasible"] = c.feasible;
  d["safe"] = c.safe;
  d["reason"] = planning::PlanIssueName(c.reason);
  d["index"] = c.index;
  d["time"] = c.time;
  d["value"] = c.value;
  return d;
}

sim::Contact ContactFromName(const std::string& name) {
  if (name == "table") return sim::Contact::kTable;
  if (name == "robot_racket") return sim::Contact::kRobotRacket;
  if (name == "opponent_racket") return sim::Contact::kOpponentRacket;
  if (name == "net") return sim::Contact::kNet;
  if (name == "floor") return sim::Contact::kFloor;
  throw py::value_error("unknown contact kind '" + name + "' (table, robot_racket, opponent_racket, net, floor)");
}

py::dict OutcomeDict(const sim::StrokeOutcome& o) {
  py::dict d;
  d["hit"] = o.hit;
  d["hit_time"] = o.hit_time;
  d["over_net"] = o.over_net;
  d["net_touched"] = o.net_touched;
  d["landed"] = o.landed;
  d["landing"] = o.landing;
  d["on_opponent_half"] = o.on_opponent_half;
  d["returned"] = o.returned;
  d["min_distance"] = o.min_distance;
  d["min_distance_time"] = o.min_distance_time;
  d["reward_time"] = o.reward_time;
  d["reward"] = o.reward;
  d["reward_pos"] = o.reward_pos;
  d["reward_vel"] = o.reward_vel;
  d["reward_samples"] = o.reward_samples;
  return d;
}

}  // namespace

void InitTrajectory(py::module_& m) {
  py::class_<JointState>(m, "JointState", "Position, velocity and acceleration of the 7 joints (quintic.h)")
      .def(py::init(&MakeState), py::arg("q"), py::arg("qd") = py::none(), py::arg("qdd") = py::none())
      .def_readwrite("q", &JointState::q)
      .def_readwrite("qd", &JointState::qd)
      .def_readwrite("qdd", &JointState::qdd);

  py::class_<Quintic>(m, "Quintic", "Fifth-order joint-space polynomial from start to end in duration (quintic.h)")
      .def(py::init<const JointState&, const JointState&, double>(), py::arg("start"), py::arg("end"),
           py::arg("duration"))
      .def_property_readonly("duration", &Quintic::duration)
      .def_property_readonly("start", &Quintic::start)
      .def_property_readonly("end", &Quintic::end)
      .def_property_readonly("coefficients", &Quintic::coefficients,
                             "(7, 6) monomial coefficients in tau = t / T, q_j = sum_k c[j, k] tau^k")
      .def("at", &Quintic::At, py::arg("t"), "JointState at t [s] (held at the boundary outside [0, T])")
      .def("evaluate", &EvaluateMany, py::arg("t"), "(q, qd, qdd), each (N, 7), at the times t (N,) [s]")
      .def("peaks", [](const Quintic& p) { return PeaksDict(p.Peaks()); },
           "dict of (7,) arrays: velocity, velocity_time, acceleration, acceleration_time");

  m.def("plan_limits_config_defaults", [] { return ToPyDict(planning::PlanLimitsConfig{}); },
        "PlanLimitsConfig defaults as a dict.");
  m.def("plan_limits_config_fields", [] { return FieldDocs(planning::PlanLimitsConfig{}); },
        "Dotted key -> (description, lower bound, upper bound, allowed strings) of PlanLimitsConfig.");
  m.def(
      "check_plan",
      [](const Quintic& plan, const py::object& wam, const py::object& table, const py::object& racket,
         const py::object& limits) {
        const auto w = ConfigFromPy<models::WamConfig>(wam, "wam");
        const auto t = ConfigFromPy<models::TableConfig>(table, "table");
        const auto r = ConfigFromPy<models::RacketGeometry>(racket, "racket");
        const auto l = ConfigFromPy<planning::PlanLimitsConfig>(limits, "plan_limits");
        planning::PlanCheck c;
        {
          py::gil_scoped_release release;
          c = planning::CheckPlan(plan, w, t, r, l);
        }
        return CheckDict(c);
      },
      py::arg("plan"), py::arg("wam") = py::none(), py::arg("table") = py::none(), py::arg("racket") = py::none(),
      py::arg("limits") = py::none(),
      "dict: feasible, safe, reason ('' or e.g. 'joint_limit'), index, time, value (plan_checks.h).\n"
      "Each config: None (defaults), a dict or YAML text merged over the defaults.");

  m.def("striking_reward_config_defaults", [] { return ToPyDict(prediction::StrikingRewardConfig{}); },
        "StrikingRewardConfig defaults as a dict (the config's reward section).");
  py::class_<prediction::StrikingReward>(m, "StrikingReward",
                                         "The striking-point paper's reward, eqs. 10-15 (striking_reward.h)")
      .def(py::init([](const py::object& config) {
             return prediction::StrikingReward(ConfigFromPy<prediction::StrikingRewardConfig>(config, "reward"));
           }),
           py::arg("config") = py::none())
      .def("reset", &prediction::StrikingReward::Reset)
      .def("add_sample", &prediction::StrikingReward::AddSample, py::arg("t"), py::arg("ball_pos"),
           py::arg("ball_vel"), py::arg("racket_pos"), py::arg("racket_vel"),
           "one sample; stored only if the racket moves towards the incoming ball")
      .def(
          "evaluate",
          [](const prediction::StrikingReward& r, double t_h) {
            const prediction::StrikingRewardValue v = r.Evaluate(t_h);
            py::dict d;
            d["reward"] = v.reward;
            d["reward_pos"] = v.reward_pos;
            d["reward_vel"] = v.reward_vel;
            d["t_h"] = v.t_h;
            d["samples"] = v.samples;
            return d;
          },
          py::arg("t_h"), "dict: reward, reward_pos, reward_vel, t_h, samples")
      .def_property_readonly("stored", &prediction::StrikingReward::stored)
      .def_property_readonly("horizon", [](const prediction::StrikingReward& r) { return r.config().Horizon(); });
  py::class_<sim::StrokeJudge>(m, "StrokeJudge", "Outcome and reward of one robot stroke (stroke_judge.h)")
      .def(py::init([](const py::object& table, const py::object& config, double ball_radius) {
             return sim::StrokeJudge(ConfigFromPy<models::TableConfig>(table, "table"),
                                       ConfigFromPy<prediction::StrikingRewardConfig>(config, "reward"), ball_radius);
           }),
           py::arg("table") = py::none(), py::arg("config") = py::none(), py::arg("ball_radius") = 0.020)
      .def("reset", &sim::StrokeJudge::Reset)
      .def("set_strike_time", &sim::StrokeJudge::SetStrikeTime, py::arg("t_h"),
           "the plan's predicted striking time t_h [s] (else the reward centres on the closest approach)")
      .def("add_sample", &sim::StrokeJudge::AddSample, py::arg("t"), py::arg("ball_pos"), py::arg("ball_vel"),
           py::arg("racket_pos"), py::arg("racket_vel"))
      .def("on_contact",
           [](sim::StrokeJudge& j, double t, const std::string& kind, const Eigen::Vector3d& pos) {
             j.OnContact(t, ContactFromName(kind), pos);
           },
           py::arg("t"), py::arg("kind"), py::arg("ball_pos"),
           "kind: 'table', 'robot_racket', 'opponent_racket', 'net' or 'floor'")
      .def("finish", [](const sim::StrokeJudge& j) { return OutcomeDict(j.Finish()); },
           "dict of the StrokeOutcome fields")
      .def_property_readonly("dropped_samples", &sim::StrokeJudge::dropped_samples)
      .def("config", [](const sim::StrokeJudge& j) { return ToPyDict(j.config()); });
}

}  // namespace ttbot::bindings
