// Python view of the striking-point paper's database estimate and selector
// (cpp/prediction/striking_database.h, learned_striking_selector.h; the documentation lives there).
#include <pybind11/eigen.h>
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <string>
#include <vector>

#include "prediction/learned_striking_selector.h"

namespace py = pybind11;

namespace ttbot::bindings {
namespace {

using prediction::StrikingDatabase;
using prediction::StrikingDatabaseConfig;
using Rows = py::array_t<double, py::array::c_style | py::array::forcecast>;

StrikingDatabaseConfig Config(int capacity, const Eigen::Vector3d& sigma_h_inv2, double gamma) {
  StrikingDatabaseConfig c;
  c.capacity = capacity;
  c.sigma_h_inv2 = sigma_h_inv2;
  c.gamma = gamma;
  try {
    c.Check();
  } catch (const std::invalid_argument& e) {
    throw py::value_error(e.what());
  }
  return c;
}

void CheckRows(const Rows& P, const char* what) {
  if (P.ndim() != 2 || P.shape(1) != 3) throw py::value_error(std::string(what) + " must be (N, 3) positions [m]");
}

std::vector<prediction::StrikingEntry> Entries(const Rows& P, const Rows& R) {
  CheckRows(P, "positions");
  if (R.ndim() != 1 || R.shape(0) != P.shape(0)) throw py::value_error("rewards must be (N,), one per position");
  std::vector<prediction::StrikingEntry> d(static_cast<std::size_t>(P.shape(0)));
  auto p = P.unchecked<2>();
  auto r = R.unchecked<1>();
  for (py::ssize_t i = 0; i < P.shape(0); ++i) d[i] = {Eigen::Vector3d(p(i, 0), p(i, 1), p(i, 2)), r(i)};
  return d;
}

}  // namespace

void InitStriking(py::module_& m) {
  py::class_<StrikingDatabase>(m, "StrikingDatabase",
                               "The striking-point database's reward estimate (eqs. 3-6), as ttbot-rt computes it.")
      .def(py::init([](int capacity, const Eigen::Vector3d& sigma_h_inv2, double gamma) {
             return StrikingDatabase(Config(capacity, sigma_h_inv2, gamma));
           }),
           py::arg("capacity") = 100, py::arg("sigma_h_inv2") = Eigen::Vector3d::Constant(100.0), py::arg("gamma") = 0.25)
      .def("set",
           [](StrikingDatabase& db, const Rows& P, const Rows& R) {
             std::string why;
             if (!db.Set(Entries(P, R), &why)) throw py::value_error(why);
           },
           py::arg("positions"), py::arg("rewards"), "Replaces the entries; ValueError with the reason (entries kept).")
      .def("evaluate",
           [](const StrikingDatabase& db, const Rows& Q) {
             CheckRows(Q, "queries");
             const py::ssize_t n = Q.shape(0);
             py::array_t<double> mu(n), c(n), var(n);
             auto q = Q.unchecked<2>();
             auto a = mu.mutable_unchecked<1>(), b = c.mutable_unchecked<1>(), v = var.mutable_unchecked<1>();
             for (py::ssize_t i = 0; i < n; ++i) {
               const prediction::StrikingEstimate e = db.Evaluate(Eigen::Vector3d(q(i, 0), q(i, 1), q(i, 2)));
               a(i) = e.mu;
               b(i) = e.confidence;
               v(i) = e.var;
             }
             return py::make_tuple(mu, c, var);
           },
           py::arg("queries"), "(mu, confidence, var) at query positions (N, 3): eqs. (3), (5), (6).")
      .def_property_readonly("size", &StrikingDatabase::size)
      .def_property_readonly("capacity", &StrikingDatabase::capacity);
}

}  // namespace ttbot::bindings
