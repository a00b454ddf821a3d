// Python view of flight prediction and striking points (cpp/prediction/*.h; the documentation
// lives there). PredictionConfig crosses as a dict or YAML text merged over the defaults with
// the loader's checks (one field list: its Serialize visitor) and comes back as a dict.
#include <pybind11/eigen.h>
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <memory>
#include <string>

#include "bindings/py_archive.h"
#include "common/yaml_archive.h"
#include "prediction/flight_predictor.h"
#include "prediction/gp_target_predictor.h"
#include "prediction/striking_points.h"
#include "wire/gp_model_message.h"

namespace py = pybind11;

namespace ttbot::bindings {
namespace {

using prediction::BallSample;
using prediction::FlightPrediction;
using prediction::PredictionConfig;
using prediction::StrikingPoint;
using prediction::StrikingPointSet;

py::dict SampleDict(const BallSample& s) {
  py::dict d;
  d["t"] = s.t;
  d["pos"] = s.pos;
  d["vel"] = s.vel;
  d["spin"] = s.spin;
  return d;
}

py::dict PointDict(const StrikingPoint& h) {
  py::dict d;
  d["t"] = h.t;
  d["pos"] = h.pos;
  d["vel"] = h.vel;
  return d;
}

// The predictor with its own preallocated output buffer; predict() keeps the last result for
// striking_point_set().
class PyPredictor {
 public:
  explicit PyPredictor(const PredictionConfig& c) : predictor_(c), result_(std::make_unique<FlightPrediction>()) {}

  py::dict Predict(double t, const Eigen::Vector3d& pos, const Eigen::Vector3d& vel, const Eigen::Vector3d& spin) {
    {
      py::gil_scoped_release release;
      predictor_.Predict(BallSample{t, pos, vel, spin}, result_.get());
    }
    const FlightPrediction& p = *result_;
    py::array_t<double> samples({static_cast<py::ssize_t>(p.n_samples), py::ssize_t{10}});
    auto a = samples.mutable_unchecked<2>();
    for (int i = 0; i < p.n_samples; ++i) {
      const BallSample& s = p.samples[i];
      a(i, 0) = s.t;
      for (int k = 0; k < 3; ++k) a(i, 1 + k) = s.pos[k], a(i, 4 + k) = s.vel[k], a(i, 7 + k) = s.spin[k];
    }
    py::list bounces;
    for (int i = 0; i < p.n_bounces; ++i) {
      const auto& b = p.bounces[i];
      py::dict d;
      d["in"] = SampleDict(b.in);
      d["out"] = SampleDict(b.out);
      d["robot_half"] = b.robot_half;
      d["next_sample"] = b.next_sample;
      bounces.append(d);
    }
    py::dict out;
    out["samples"] = samples;
    out["bounces"] = bounces;
    out["robot_bounce"] = p.robot_bounce >= 0 ? py::object(bounces[p.robot_bounce]) : py::none();
    out["towards_robot"] = p.towards_robot;
    out["plane_crossing"] = p.crossed_plane ? py::object(SampleDict(p.crossing)) : py::none();
    out["crossing_sample"] = p.crossing_sample;
    out["valid"] = p.valid;
    out["stop"] = prediction::StopName(p.stop);
    return out;
  }

  StrikingPointSet StrikingPoints(double t_now) const {
    StrikingPointSet set;
    prediction::BuildStrikingPointSet(*result_, predictor_.config(), t_now, &set);
    return set;
  }

  const PredictionConfig& config() const { return predictor_.config(); }

 private:
  prediction::FlightPredictor predictor_;
  std::unique_ptr<FlightPrediction> result_;
};

py::array_t<double> PointsArray(const StrikingPointSet& set) {
  py::array_t<double> out({static_cast<py::ssize_t>(set.size), py::ssize_t{7}});
  auto a = out.mutable_unchecked<2>();
  for (int i = 0; i < set.size; ++i) {
    const StrikingPoint& h = set.points[i];
    a(i, 0) = h.t;
    for (int k = 0; k < 3; ++k) a(i, 1 + k) = h.pos[k], a(i, 4 + k) = h.vel[k];
  }
  return out;
}

// A model decoded and validated as ttbot-rt does (a push or a file), then built; ValueError with
// ttbot-rt's refusal reason.
std::unique_ptr<prediction::GpTargetPredictor> BuildGp(bool ok, const prediction::GpTargetModel& model,
                                                       const std::string& reason) {
  if (!ok) throw py::value_error(reason);
  try {
    return std::make_unique<prediction::GpTargetPredictor>(model);
  } catch (const std::invalid_argument& e) {
    throw py::value_error(std::string("invalid model: ") + e.what());
  }
}

}  // namespace

void InitPrediction(py::module_& m) {
  using prediction::GpTargetPredictor;
  py::class_<GpTargetPredictor>(m, "GpTargetPredictor",
                                "The GP target predictor ttbot-rt runs (prediction/gp_target_predictor.h)")
      .def_static("from_bytes",
                  [](const py::bytes& data) {
                    const std::string b = data;
                    prediction::GpTargetModel model;
                    std::string reason;
                    const bool ok = wire::DecodeGpModel(reinterpret_cast<const uint8_t*>(b.data()), b.size(), &model,
                                                        &reason);
                    return BuildGp(ok, model, reason);
                  },
                  py::arg("data"), "From an encoded gp_target_model_t, with ttbot-rt's checks (ValueError: the reason)")
      .def_static("from_file",
                  [](const std::string& path) {
                    prediction::GpTargetModel model;
                    std::string reason;
                    const bool ok = wire::LoadGpModelFile(path, &model, &reason);
                    return BuildGp(ok, model, reason);
                  },
                  py::arg("path"), "From a model file, with ttbot-rt's checks (ValueError: the reason)")
      .def("predict",
           [](GpTargetPredictor& p, const py::array_t<double, py::array::c_style | py::array::forcecast>& X) {
             if (X.ndim() != 2 || X.shape(1) != p.n_inputs())
               throw py::value_error("X must be (q, " + std::to_string(p.n_inputs()) + ")");
             const py::ssize_t q = X.shape(0);
             py::array_t<double> mean({q, py::ssize_t{2}}), var({q, py::ssize_t{2}});
             auto x = X.unchecked<2>();
             auto mu = mean.mutable_unchecked<2>();
             auto v = var.mutable_unchecked<2>();
             for (py::ssize_t i = 0; i < q; ++i) p.PredictInputs(x.data(i, 0), mu.mutable_data(i, 0), v.mutable_data(i, 0));
             return py::make_tuple(mean, var);
           },
           py::arg("X"),
           "Mean (q, 2) and variance (q, 2) of X and Z (the target's, noise included) at raw inputs X (q, d): d = 15 (FEATURES_STROKE) or 16 (FEATURES_STROKE_SWING; a NaN time since the swing start gives the prior)")
      .def_property_readonly("version", &GpTargetPredictor::version)
      .def_property_readonly("n_inputs", &GpTargetPredictor::n_inputs)
      .def_property_readonly("n_inducing", &GpTargetPredictor::n_inducing)
      .def_property_readonly("n_blocks", &GpTargetPredictor::n_blocks)
      .def_property_readonly("max_block", &GpTargetPredictor::max_block);

  m.def("prediction_config_defaults", [] { return ToPyDict(PredictionConfig{}); },
        "PredictionConfig defaults as a dict.");
  m.def("prediction_config_fields", [] { return FieldDocs(PredictionConfig{}); },
        "Dotted key -> (description, lower bound, upper bound, allowed strings) of PredictionConfig.");

  py::class_<StrikingPointSet>(m, "StrikingPointSet", "The set H of prospective striking points (striking_points.h)")
      .def_property_readonly("points", &PointsArray, "(N, 7) array of rows t, pos, vel in increasing t")
      .def_readonly("truncated", &StrikingPointSet::truncated)
      .def_readonly("plane_x", &StrikingPointSet::plane_x)
      .def_readonly("plane_crossing_index", &StrikingPointSet::plane_crossing_index)
      .def("__len__", [](const StrikingPointSet& s) { return s.size; });

  py::class_<prediction::VirtualPlaneSelector>(m, "VirtualPlaneSelector",
                                               "Virtual-hitting-plane heuristic (striking_points.h)")
      .def(py::init<>())
      .def("select", [](prediction::VirtualPlaneSelector& sel, const StrikingPointSet& set) -> py::object {
        StrikingPoint h;
        return sel.Select(set, &h) ? py::object(PointDict(h)) : py::none();
      }, py::arg("set"), "The chosen striking point {t, pos, vel}, or None when H is empty.");

  py::class_<PyPredictor>(m, "FlightPredictor", "Nominal-model flight prediction (flight_predictor.h)")
      .def(py::init([](const py::object& config) { return PyPredictor(ConfigFromPy<PredictionConfig>(config, "prediction")); }),
           py::arg("config") = py::none(), "config: None (defaults), a dict or YAML text merged over the defaults")
      .def("config", [](const PyPredictor& p) { return ToPyDict(p.config()); })
      .def("predict", &PyPredictor::Predict, py::arg("t"), py::arg("pos"), py::arg("vel"),
           py::arg("spin") = Eigen::Vector3d::Zero(),
           "dict: samples (N, 10: t, pos, vel, spin), bounces [{in, out, robot_half, next_sample}], robot_bounce,\n"
           "towards_robot, plane_crossing {t, pos, vel, spin} or None, crossing_sample, valid, stop")
      .def("striking_point_set", &PyPredictor::StrikingPoints, py::arg("t_now"),
           "H from the last predict() call, for the current time t_now [s].");
}

}  // namespace ttbot::bindings
