// Python view of the racket hitting state (cpp/planning/racket_hitting_state.h; the
// documentation lives there). HittingStateConfig, TableConfig and RacketGeometry cross as a dict
// or YAML text merged over the defaults with the loader's checks (one field list: their
// Serialize visitors); the config comes back as a dict, a result as a dict of its fields.
#include <pybind11/eigen.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <string>

#include "bindings/py_archive.h"
#include "common/yaml_archive.h"
#include "planning/racket_hitting_state.h"

namespace py = pybind11;

namespace ttbot::bindings {
namespace {

using planning::HittingState;
using planning::HittingStateConfig;
using planning::RacketHittingState;

py::dict StateDict(const HittingState& s) {
  py::dict d;
  d["status"] = planning::HittingStatusName(s.status);
  d["converged"] = s.converged;
  d["normal"] = s.normal;
  d["racket_velocity"] = s.racket_velocity;
  d["racket_center"] = s.racket_center;
  d["ball_velocity_out"] = s.ball_velocity_out;
  d["ball_spin_out"] = s.ball_spin_out;
  d["landing"] = s.landing;
  d["flight_time"] = s.flight_time;
  d["net_clearance"] = s.net_clearance;
  d["residual"] = s.residual;
  d["landing_error"] = s.landing_error;
  d["iterations"] = s.iterations;
  return d;
}

}  // namespace

void InitHitting(py::module_& m) {
  m.def("hitting_state_config_defaults", [] { return ToPyDict(HittingStateConfig{}); },
        "HittingStateConfig defaults as a dict.");
  m.def("hitting_state_config_fields", [] { return FieldDocs(HittingStateConfig{}); },
        "Dotted key -> (description, lower bound, upper bound, allowed strings) of HittingStateConfig.");

  py::class_<RacketHittingState>(m, "RacketHittingState",
                                 "Racket normal and velocity that return a ball onto a target (racket_hitting_state.h)")
      .def(py::init([](const py::object& config, const py::object& table, const py::object& racket) {
             return RacketHittingState(ConfigFromPy<HittingStateConfig>(config, "hitting"),
                                       ConfigFromPy<models::TableConfig>(table, "table"),
                                       ConfigFromPy<models::RacketGeometry>(racket, "racket"));
           }),
           py::arg("config") = py::none(), py::arg("table") = py::none(), py::arg("racket") = py::none(),
           "config, table, racket: None (defaults), a dict or YAML text merged over the defaults")
      .def("config", [](const RacketHittingState& r) { return ToPyDict(r.config()); })
      .def(
          "compute",
          [](const RacketHittingState& r, const Eigen::Vector3d& pos, const Eigen::Vector3d& vel,
             const Eigen::Vector3d& spin, const py::object& target, double t) {
            prediction::StrikingPoint h;
            h.t = t;
            h.pos = pos;
            h.vel = vel;
            HittingState s;
            if (target.is_none()) {
              py::gil_scoped_release release;
              r.Compute(h, spin, &s);
            } else {
              const Eigen::Vector2d xy = target.cast<Eigen::Vector2d>();
              py::gil_scoped_release release;
              r.Compute(h, spin, xy, &s);
            }
            return StateDict(s);
          },
          py::arg("pos"), py::arg("vel"), py::arg("spin") = Eigen::Vector3d::Zero(), py::arg("target") = py::none(),
          py::arg("t") = 0.0,
          "Hitting state for the ball at pos [m] with incoming vel [m/s] and spin [rad/s]; target (x, y) [m]\n"
          "or None for the configured one. dict: status, converged, normal, racket_velocity, racket_center,\n"
          "ball_velocity_out, ball_spin_out, landing, flight_time, net_clearance, residual, landing_error,\n"
          "iterations.");
}

}  // namespace ttbot::bindings
