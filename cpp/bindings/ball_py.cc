// Python view of the ball's truth physics (cpp/world/ball_*.h, launcher.h). Names match the
// C++ ones (snake_case methods); the documentation lives in the C++ headers.
#include <pybind11/eigen.h>
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <cstddef>
#include <string>
#include <vector>

#include "bindings/py_archive.h"
#include "common/random.h"
#include "common/yaml_archive.h"
#include "models/ball_contact.h"
#include "models/ball_flight.h"
#include "models/ball_model.h"
#include "sim/world/ball_simulator.h"
#include "sim/world/launcher.h"

namespace py = pybind11;

namespace ttbot::bindings {
namespace {

using models::BallState;

// Defines one Python property per field of a Serialize struct, by the field's offset in a
// default instance. Setters check the field's Limits like the YAML loader does.
template <class T>
class PropertyBinder {
 public:
  explicit PropertyBinder(py::class_<T>* cls) : cls_(cls) {}
  void Bind() { base_.Serialize(this); }
  template <typename F>
  void Visit(const char* name, F* field, const char* doc, common::Limits limits = {}) {
    const std::ptrdiff_t off = reinterpret_cast<char*>(field) - reinterpret_cast<char*>(&base_);
    auto at = [off](T& self) -> F& { return *reinterpret_cast<F*>(reinterpret_cast<char*>(&self) + off); };
    auto set = [at, limits, name](T& self, const F& v) {
      Check(name, v, limits);
      at(self) = v;
    };
    if constexpr (common::IsSerializable<F>::value) {
      cls_->def_property(name, py::cpp_function([at](T& self) -> F& { return at(self); },
                                                py::return_value_policy::reference_internal),
                         set, doc);
    } else {
      cls_->def_property(name, [at](T& self) { return at(self); }, set, doc);
    }
  }

 private:
  template <typename F>
  static void Check(const char* name, const F& v, const common::Limits& l) {
    if constexpr (std::is_arithmetic_v<F>) {
      if (!(static_cast<double>(v) >= l.lo && static_cast<double>(v) <= l.hi))
        throw py::value_error(std::string(name) + ": " + std::to_string(static_cast<double>(v)) +
                              " is out of range [" + common::internal::FormatNumber(l.lo) + ", " +
                              common::internal::FormatNumber(l.hi) + "]");
    } else if constexpr (common::IsStdArray<F>::value) {
      for (const auto& e : v) Check(name, e, l);
    } else if constexpr (std::is_same_v<F, std::string>) {
      if (l.choices.empty()) return;
      for (const auto& c : l.choices) if (c == v) return;
      throw py::value_error(std::string(name) + ": '" + v + "' is not an admissible choice");
    }
  }

  py::class_<T>* cls_;
  T base_{};
};

// A parameter struct: default constructor, keyword construction, one property per field,
// to_dict(), field_docs(), update_yaml(text) (checked merge) and a repr.
template <class T>
py::class_<T> BindConfig(py::module_& m, const char* name, const char* doc) {
  py::class_<T> cls(m, name, doc);
  cls.def(py::init([](const py::kwargs& kw) {
    T value;
    py::object obj = py::cast(&value, py::return_value_policy::reference);
    for (auto item : kw) py::setattr(obj, item.first, item.second);
    return value;
  }));
  PropertyBinder<T>(&cls).Bind();
  cls.def("to_dict", [](const T& self) { return ToPyDict(self); });
  cls.def_static("field_docs", []() { return FieldDocs(T{}); });
  cls.def("update_yaml", [name](T& self, const std::string& text) {
    common::LoadYamlString(text, name, &self);
  }, py::arg("text"), "Merges YAML (or JSON) text over the current values, with the loader's checks.");
  cls.def("__repr__", [name](const T& self) {
    return std::string(name) + "(" + py::str(ToPyDict(self)).cast<std::string>() + ")";
  });
  return cls;
}

// TableConfig and RacketGeometry belong to the world package's bindings; here they are given
// as None (defaults), a dict of fields merged with the YAML loader's checks, or the object itself.
template <class T>
T StructFromPy(const py::object& obj, const char* what) {
  T value;
  if (obj.is_none()) return value;
  if (py::isinstance<py::dict>(obj)) {
    const std::string json = py::module_::import("json").attr("dumps")(obj).cast<std::string>();
    common::LoadYamlString(json, what, &value);
    return value;
  }
  return obj.cast<T>();
}

Eigen::Vector4d QuatToWxyz(const Eigen::Quaterniond& q) { return {q.w(), q.x(), q.y(), q.z()}; }
Eigen::Quaterniond WxyzToQuat(const Eigen::Vector4d& v) {
  return Eigen::Quaterniond(v[0], v[1], v[2], v[3]).normalized();
}

py::array_t<double> StatesToArray(const std::vector<BallState>& states) {
  py::array_t<double> out({static_cast<py::ssize_t>(states.size()), py::ssize_t{9}});
  auto a = out.mutable_unchecked<2>();
  for (std::size_t i = 0; i < states.size(); ++i)
    for (int k = 0; k < 3; ++k) {
      a(i, k) = states[i].pos[k];
      a(i, 3 + k) = states[i].vel[k];
      a(i, 6 + k) = states[i].spin[k];
    }
  return out;
}

void BindStateAndFlight(py::module_& m) {
  py::class_<BallState>(m, "BallState", "Ball centre position [m], velocity [m/s], spin [rad/s]; world frame")
      .def(py::init([](const Eigen::Vector3d& pos, const Eigen::Vector3d& vel, const Eigen::Vector3d& spin) {
             return BallState{pos, vel, spin};
           }),
           py::arg("pos") = Eigen::Vector3d::Zero(), py::arg("vel") = Eigen::Vector3d::Zero(),
           py::arg("spin") = Eigen::Vector3d::Zero())
      .def_readwrite("pos", &BallState::pos)
      .def_readwrite("vel", &BallState::vel)
      .def_readwrite("spin", &BallState::spin)
      .def("copy", [](const BallState& s) { return s; })
      .def("__repr__", [](const BallState& s) {
        return "BallState(pos=" + py::str(py::cast(s.pos)).cast<std::string>() +
               ", vel=" + py::str(py::cast(s.vel)).cast<std::string>() +
               ", spin=" + py::str(py::cast(s.spin)).cast<std::string>() + ")";
      });

  py::class_<common::Rng>(m, "Rng", "Deterministic xoshiro256** generator (common/random.h)")
      .def(py::init<uint64_t>(), py::arg("seed"))
      .def("next_u64", &common::Rng::NextU64)
      .def("uniform01", &common::Rng::Uniform01)
      .def("uniform", &common::Rng::Uniform, py::arg("lo"), py::arg("hi"))
      .def("normal", &common::Rng::Normal, py::arg("mean") = 0.0, py::arg("stddev") = 1.0);

  BindConfig<models::BallCoefficients>(m, "BallCoefficients", "Ball flight and contact coefficients");
  BindConfig<sim::BallModelConfig>(m, "BallModelConfig", "Nominal coefficients and per-serve spreads")
      .def("draw", &sim::BallModelConfig::Draw, py::arg("rng"));

  m.def(
      "ball_acceleration",
      [](const Eigen::Vector3d& v, const Eigen::Vector3d& w, const models::BallCoefficients& c) {
        return models::BallAcceleration(v, w, c);
      },
      py::arg("vel"), py::arg("spin"), py::arg("coefficients"));
  m.def("flight_step_rk4", [](const models::BallCoefficients& c, double dt, const BallState& s) {
    BallState out = s;
    models::FlightStepRk4(c, dt, &out);
    return out;
  }, py::arg("coefficients"), py::arg("dt"), py::arg("state"), "One RK4 step; returns the new state.");
  m.def("integrate_flight", [](const models::BallCoefficients& c, double dt, int n_steps, const BallState& s) {
    if (n_steps < 0) throw py::value_error("n_steps must be >= 0");
    std::vector<BallState> traj(n_steps + 1);
    BallState state = s;
    {
      py::gil_scoped_release release;
      models::IntegrateFlight(c, dt, n_steps, &state, traj.data());
    }
    return StatesToArray(traj);
  }, py::arg("coefficients"), py::arg("dt"), py::arg("n_steps"), py::arg("state"),
     "Free flight; returns an (n_steps + 1, 9) array of [pos, vel, spin] rows.");
}

void BindContact(py::module_& m) {
  py::class_<models::ContactSurface>(m, "ContactSurface")
      .def(py::init([](const Eigen::Vector3d& n, const Eigen::Vector3d& v, double e, double mu) {
             return models::ContactSurface{n.normalized(), v, e, mu};
           }),
           py::arg("normal") = Eigen::Vector3d::UnitZ(), py::arg("point_velocity") = Eigen::Vector3d::Zero(),
           py::arg("restitution") = 0.93, py::arg("friction") = 0.25)
      .def_readwrite("normal", &models::ContactSurface::normal)
      .def_readwrite("point_velocity", &models::ContactSurface::point_velocity)
      .def_readwrite("restitution", &models::ContactSurface::restitution)
      .def_readwrite("friction", &models::ContactSurface::friction);
  py::class_<models::ContactResult>(m, "ContactResult")
      .def_readonly("applied", &models::ContactResult::applied)
      .def_readonly("sliding", &models::ContactResult::sliding)
      .def_readonly("normal_speed_in", &models::ContactResult::normal_speed_in)
      .def_readonly("normal_impulse", &models::ContactResult::normal_impulse)
      .def_readonly("tangential_impulse", &models::ContactResult::tangential_impulse);
  m.def("apply_ball_contact", [](const models::ContactSurface& surf, double mass, double radius, BallState& s) {
    return models::ApplyBallContact(surf, mass, radius, &s);
  }, py::arg("surface"), py::arg("mass"), py::arg("radius"), py::arg("state"),
     "Applies the contact impulse to `state` in place; returns the ContactResult.");
  m.def("rigid_point_velocity", &models::RigidPointVelocity, py::arg("velocity"),
        py::arg("angular_velocity"), py::arg("center"), py::arg("point"));
}

void BindSimulator(py::module_& m) {
  using sim::RacketMotion;
  py::class_<RacketMotion>(m, "RacketMotion", "A racket's motion over one step; orientations as (w, x, y, z)")
      .def(py::init([](const Eigen::Vector3d& c0, const Eigen::Vector3d& c1, const Eigen::Vector4d& q0,
                       const Eigen::Vector4d& q1, const Eigen::Vector3d& v, const Eigen::Vector3d& w, int id) {
             return RacketMotion{c0, c1, WxyzToQuat(q0), WxyzToQuat(q1), v, w, id};
           }),
           py::arg("center0"), py::arg("center1"), py::arg("orient0") = Eigen::Vector4d(1, 0, 0, 0),
           py::arg("orient1") = Eigen::Vector4d(1, 0, 0, 0), py::arg("velocity") = Eigen::Vector3d::Zero(),
           py::arg("angular_velocity") = Eigen::Vector3d::Zero(), py::arg("id") = 0)
      .def_readwrite("center0", &RacketMotion::center0)
      .def_readwrite("center1", &RacketMotion::center1)
      .def_property("orient0", [](const RacketMotion& r) { return QuatToWxyz(r.orient0); },
                    [](RacketMotion& r, const Eigen::Vector4d& q) { r.orient0 = WxyzToQuat(q); })
      .def_property("orient1", [](const RacketMotion& r) { return QuatToWxyz(r.orient1); },
                    [](RacketMotion& r, const Eigen::Vector4d& q) { r.orient1 = WxyzToQuat(q); })
      .def_readwrite("velocity", &RacketMotion::velocity)
      .def_readwrite("angular_velocity", &RacketMotion::angular_velocity)
      .def_readwrite("id", &RacketMotion::id);

  using sim::ContactEvent;
  py::class_<ContactEvent> ev(m, "ContactEvent");
  py::enum_<ContactEvent::Kind>(ev, "Kind")
      .value("kTable", ContactEvent::kTable)
      .value("kNet", ContactEvent::kNet)
      .value("kFloor", ContactEvent::kFloor)
      .value("kRacket", ContactEvent::kRacket)
      .export_values();
  ev.def_readonly("kind", &ContactEvent::kind)
      .def_readonly("racket_id", &ContactEvent::racket_id)
      .def_readonly("time_in_step", &ContactEvent::time_in_step)
      .def_readonly("pos", &ContactEvent::pos)
      .def_readonly("normal", &ContactEvent::normal)
      .def_readonly("normal_speed_in", &ContactEvent::normal_speed_in)
      .def_readonly("normal_speed_out", &ContactEvent::normal_speed_out)
      .def_readonly("sliding", &ContactEvent::sliding)
      .def("__repr__", [](const ContactEvent& e) {
        static const char* kinds[] = {"table", "net", "floor", "racket"};
        return std::string("ContactEvent(") + kinds[e.kind] + ", t=" + std::to_string(e.time_in_step) +
               ", v_in=" + std::to_string(e.normal_speed_in) + ")";
      });

  using sim::BallSimulator;
  py::class_<BallSimulator>(m, "BallSimulator")
      .def(py::init([](const py::object& table, const py::object& racket) {
             return BallSimulator(StructFromPy<models::TableConfig>(table, "table"),
                                  StructFromPy<models::RacketGeometry>(racket, "racket"));
           }),
           py::arg("table") = py::none(), py::arg("racket") = py::none(),
           "table, racket: None (defaults) or a dict of TableConfig / RacketGeometry fields")
      .def_readonly_static("kMaxRackets", &BallSimulator::kMaxRackets)
      .def("set_coefficients", &BallSimulator::SetCoefficients, py::arg("coefficients"))
      .def("coefficients", &BallSimulator::coefficients)
      .def("reset", &BallSimulator::Reset, py::arg("state"))
      .def("state", &BallSimulator::state)
      .def("step", [](BallSimulator& sim, double dt, const std::vector<RacketMotion>& rackets, int max_events) {
        if (!(dt > 0.0)) throw py::value_error("dt must be > 0");
        if (static_cast<int>(rackets.size()) > BallSimulator::kMaxRackets) throw py::value_error("too many rackets");
        std::vector<ContactEvent> events(max_events);
        const int n = sim.Step(dt, rackets.data(), static_cast<int>(rackets.size()), events.data(), max_events);
        events.resize(n);
        return events;
      }, py::arg("dt"), py::arg("rackets") = std::vector<RacketMotion>{}, py::arg("max_events") = 16,
         "Advances by dt [s]; returns the list of ContactEvent of this step.")
      .def("static_distance", [](const BallSimulator& sim, ContactEvent::Kind kind, const Eigen::Vector3d& pos) {
        Eigen::Vector3d n;
        const double d = sim.StaticDistance(kind, pos, &n);
        return py::make_tuple(d, n);
      }, py::arg("kind"), py::arg("pos"), "(signed distance [m], unit normal) of the ball surface")
      .def("deep_penetrations", &BallSimulator::deep_penetrations)
      .def("dropped_events", &BallSimulator::dropped_events);
}

void BindLauncher(py::module_& m) {
  BindConfig<sim::LauncherConfig>(m, "LauncherConfig", "Ball launcher distributions");
  py::class_<sim::Serve>(m, "Serve")
      .def_readonly("time", &sim::Serve::time)
      .def_readonly("state", &sim::Serve::state)
      .def_readonly("coefficients", &sim::Serve::coefficients);
  py::class_<sim::BallLauncher>(m, "BallLauncher")
      .def(py::init<const sim::LauncherConfig&, const sim::BallModelConfig&, uint64_t>(),
           py::arg("config"), py::arg("ball"), py::arg("seed"))
      .def(py::init<const sim::LauncherConfig&, uint64_t>(), py::arg("config"), py::arg("seed"))
      .def("next_serve", &sim::BallLauncher::NextServe)
      .def("config", &sim::BallLauncher::config);
}

}  // namespace

void InitBall(py::module_& m) {
  BindStateAndFlight(m);
  BindContact(m);
  BindSimulator(m);
  BindLauncher(m);
}

}  // namespace ttbot::bindings
