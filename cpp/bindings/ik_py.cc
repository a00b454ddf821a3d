// Python view of the racket IK (cpp/kinematics/racket_ik.h; the documentation lives there).
// WamConfig and RacketIkConfig cross as a dict or YAML text merged over the defaults, with the
// loader's checks (one field list: their Serialize visitors), and come back as dicts.
#include <pybind11/eigen.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <string>

#include "bindings/py_archive.h"
#include "common/yaml_archive.h"
#include "kinematics/racket_ik.h"

namespace py = pybind11;

namespace ttbot::bindings {
namespace {

using Eigen::Vector3d;
using kinematics::IkResult;
using kinematics::JointVector;
using kinematics::RacketIk;
using kinematics::RacketIkConfig;

py::dict ResultDict(const IkResult& r) {
  py::dict d;
  d["status"] = kinematics::IkStatusName(r.status);
  d["ok"] = r.ok();
  d["q"] = r.q;
  d["position_error"] = r.position_error;
  d["normal_error"] = r.normal_error;
  d["iterations"] = r.iterations;
  d["start"] = r.start;
  return d;
}

}  // namespace

void InitIk(py::module_& m) {
  m.def("racket_ik_config_defaults", [] { return ToPyDict(RacketIkConfig{}); }, "RacketIkConfig defaults as a dict.");
  m.def("racket_ik_config_fields", [] { return FieldDocs(RacketIkConfig{}); },
        "Dotted key -> (description, lower bound, upper bound, allowed strings) of RacketIkConfig.");

  py::class_<RacketIk>(m, "RacketIk", "5-D racket IK: blade centre and normal (kinematics/racket_ik.h)")
      .def(py::init([](const py::object& wam, const py::object& config) {
             const auto w = ConfigFromPy<models::WamConfig>(wam, "wam");
             w.Check();
             return RacketIk(w, ConfigFromPy<RacketIkConfig>(config, "racket_ik"));
           }),
           py::arg("wam") = py::none(), py::arg("config") = py::none(),
           "wam, config: None (defaults), a dict or YAML text merged over the defaults")
      .def("config", [](const RacketIk& ik) { return ToPyDict(ik.config()); })
      .def(
          "solve",
          [](const RacketIk& ik, const Vector3d& position, const Vector3d& normal, const JointVector& seed,
             const JointVector& rest) {
            IkResult r;
            {
              py::gil_scoped_release release;
              r = ik.Solve(position, normal, seed, rest);
            }
            return ResultDict(r);
          },
          py::arg("position"), py::arg("normal"), py::arg("seed"), py::arg("rest"),
          "dict: status, ok, q (7), position_error [m], normal_error [rad], iterations, start")
      .def("joint_velocity", &RacketIk::JointVelocity, py::arg("q"), py::arg("normal"), py::arg("velocity"),
           "q_dot (7) [rad/s] moving the blade centre with velocity [m/s], the normal not turning")
      .def(
          "racket_pose",
          [](const RacketIk& ik, const JointVector& q) {
            Vector3d p, n;
            ik.RacketPose(q, &p, &n);
            return std::make_pair(p, n);
          },
          py::arg("q"), "(blade centre, blade normal) at q, world frame")
      .def_property_readonly("reach", &RacketIk::reach)
      .def_property_readonly("lower", &RacketIk::lower, "joint bounds Solve keeps q in (limits minus margin)")
      .def_property_readonly("upper", &RacketIk::upper);
}

}  // namespace ttbot::bindings
