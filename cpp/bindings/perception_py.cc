// Python view of ball state estimation (cpp/perception/ball_filter.h; the documentation lives
// there). BallFilterConfig crosses as a dict or YAML text merged over the defaults with the
// loader's checks (one field list: its Serialize visitor) and comes back as a dict.
#include <pybind11/eigen.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <string>

#include "bindings/py_archive.h"
#include "perception/ball_filter.h"
#include "perception/calibration_io.h"
#include "world/camera_rig.h"

namespace py = pybind11;

namespace ttbot::bindings {
namespace {

using perception::BallEstimate;
using perception::BallFilter;
using perception::BallFilterConfig;

py::dict EstimateDict(const BallEstimate& e) {
  py::dict d;
  d["t"] = e.t;
  d["pos"] = e.pos;
  d["vel"] = e.vel;
  d["cov"] = e.cov;
  d["spin"] = e.spin;
  d["spin_cov"] = e.spin_cov;
  d["spin_pv_cov"] = e.spin_pv_cov;
  return d;
}

}  // namespace

void InitPerception(py::module_& m) {
  m.def(
      "write_rig_calibrations",
      [](const std::string& dir, const py::object& rig) {
        const auto r = ConfigFromPy<world::CameraRig>(rig, "cameras");
        auto paths = perception::WriteRigCalibrations(dir, r.ball_cameras);
        for (auto& p : perception::WriteRigCalibrations(dir, r.opponent_cameras)) paths.push_back(p);
        return paths;
      },
      py::arg("dir"), py::arg("rig") = py::none(),
      "Writes <dir>/<camera>.yaml (OpenCV FileStorage) for every camera of the rig (default: the\n"
      "world's cameras); returns the paths.");
  m.def(
      "read_calibration",
      [](const std::string& path) {
        std::string name;
        const perception::CameraModel c = perception::ReadCalibration(path, &name);
        py::dict d;
        d["camera_name"] = name;
        d["image_size"] = py::make_tuple(c.width, c.height);
        d["fx"] = c.fx, d["fy"] = c.fy, d["cx"] = c.cx, d["cy"] = c.cy;
        d["distortion"] = c.distortion;
        d["R"] = c.R;
        d["t"] = c.t;
        d["center"] = c.Center();
        return d;
      },
      py::arg("path"), "One calibration file (OpenCV FileStorage YAML) as a dict; RuntimeError names the file and key.");
  m.def(
      "project_points",
      [](const py::object& camera, const Eigen::Matrix<double, Eigen::Dynamic, 3, Eigen::RowMajor>& points) {
        const perception::CameraModel c =
            perception::CameraModel::FromConfig(ConfigFromPy<world::CameraConfig>(camera, "camera"));
        Eigen::Matrix<double, Eigen::Dynamic, 2, Eigen::RowMajor> px(points.rows(), 2);
        Eigen::Array<bool, Eigen::Dynamic, 1> ok(points.rows());
        for (Eigen::Index i = 0; i < points.rows(); ++i) {
          Eigen::Vector2d p;
          ok[i] = c.Project(points.row(i).transpose(), &p);
          px.row(i) = p.transpose();
        }
        return py::make_tuple(px, ok);
      },
      py::arg("camera"), py::arg("points"),
      "Pixels of world points (N x 3) in a rig camera (a world.cameras entry as a dict): (N x 2, ok[N]),\n"
      "ok false behind the camera.");
  m.def("ball_filter_config_defaults", [] { return ToPyDict(BallFilterConfig{}); },
        "BallFilterConfig defaults as a dict.");
  m.def("ball_filter_config_fields", [] { return FieldDocs(BallFilterConfig{}); },
        "Dotted key -> (description, lower bound, upper bound, allowed strings) of BallFilterConfig.");

  py::class_<BallFilter>(m, "BallFilter", "Ball EKF on the drag model / quadratic-fit estimator (ball_filter.h)")
      .def(py::init([](const py::object& config) { return BallFilter(ConfigFromPy<BallFilterConfig>(config, "ball_filter")); }),
           py::arg("config") = py::none(), "config: None (defaults), a dict or YAML text merged over the defaults")
      .def("config", [](const BallFilter& f) { return ToPyDict(f.config()); })
      .def("update", [](BallFilter& f, double t, const Eigen::Vector3d& z) {
             return std::string(perception::OutcomeName(f.Update(t, z)));
           }, py::arg("t"), py::arg("z"),
           "Processes the measured ball centre z [m] at t [s]; returns the outcome: 'ignored', 'init_point',\n"
           "'initialised', 'accepted', 'rejected' or 'new_flight'.")
      .def("predict", [](const BallFilter& f, double t) -> py::object {
             BallEstimate e;
             return f.Predict(t, &e) ? py::object(EstimateDict(e)) : py::none();
           }, py::arg("t"), "{t, pos, vel, cov (6x6 of p, v), spin, spin_cov (3x3), spin_pv_cov (3x6: Cov(w, (p, v)))}\n"
           "propagated to t, or None without a track; the spin entries are zeros when not estimated.")
      .def("reset", &BallFilter::Reset, py::arg("t"), "Drops the track; measurements before t are ignored.")
      .def_property_readonly("status", [](const BallFilter& f) { return std::string(perception::StatusName(f.status())); })
      .def_property_readonly("estimate", [](const BallFilter& f) { return EstimateDict(f.estimate()); })
      .def_property_readonly("rejected", &BallFilter::rejected)
      .def_property_readonly("new_flights", &BallFilter::new_flights)
      .def_property_readonly("bounces", &BallFilter::bounces)
      .def_property_readonly("ignored", &BallFilter::ignored);
}

}  // namespace ttbot::bindings
