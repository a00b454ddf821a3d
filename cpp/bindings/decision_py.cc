// Python view of the preparation decision (cpp/decision/*.h; the documentation lives there): the
// learned reaction policy ttbot-rt runs, built from a policy_model_t with ttbot-rt's checks.
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>

#include <memory>
#include <string>

#include "decision/decision_state.h"
#include "decision/lspi_policy.h"
#include "wire/policy_model_message.h"

namespace py = pybind11;

namespace ttbot::bindings {
namespace {

using decision::LspiPolicy;

// A model decoded and validated as ttbot-rt does (a push or a file), then built (`seed`: its
// exploration Rng's; q and greedy do not draw); ValueError with ttbot-rt's refusal reason.
std::unique_ptr<LspiPolicy> BuildPolicy(bool ok, const decision::LspiPolicyModel& model, const std::string& reason,
                                        uint64_t seed) {
  if (!ok) throw py::value_error(reason);
  try {
    return std::make_unique<LspiPolicy>(model, seed);
  } catch (const std::invalid_argument& e) {
    throw py::value_error(std::string("invalid model: ") + e.what());
  }
}

using States = py::array_t<double, py::array::c_style | py::array::forcecast>;

void CheckStates(const States& X) {
  if (X.ndim() != 2 || X.shape(1) != decision::kDecisionStateSize)
    throw py::value_error("X must be (N, " + std::to_string(decision::kDecisionStateSize) +
                          "): decision states (decision_t.state)");
}

}  // namespace

void InitDecision(py::module_& m) {
  py::class_<LspiPolicy>(m, "LspiPolicy", "The learned reaction policy ttbot-rt runs (decision/lspi_policy.h)")
      .def_static("from_bytes",
                  [](const py::bytes& data, uint64_t seed) {
                    const std::string b = data;
                    decision::LspiPolicyModel model;
                    std::string reason;
                    const bool ok = wire::DecodePolicyModel(reinterpret_cast<const uint8_t*>(b.data()), b.size(),
                                                            &model, &reason);
                    return BuildPolicy(ok, model, reason, seed);
                  },
                  py::arg("data"), py::arg("seed") = 0,
                  "From an encoded policy_model_t, with ttbot-rt's checks (ValueError: the reason)")
      .def_static("from_file",
                  [](const std::string& path, uint64_t seed) {
                    decision::LspiPolicyModel model;
                    std::string reason;
                    const bool ok = wire::LoadPolicyModelFile(path, &model, &reason);
                    return BuildPolicy(ok, model, reason, seed);
                  },
                  py::arg("path"), py::arg("seed") = 0,
                  "From a model file, with ttbot-rt's checks (ValueError: the reason)")
      .def("q",
           [](const LspiPolicy& p, const States& X) {
             CheckStates(X);
             const py::ssize_t n = X.shape(0);
             py::array_t<double> out({n, py::ssize_t{decision::kNumActions}});
             auto x = X.unchecked<2>();
             auto q = out.mutable_unchecked<2>();
             for (py::ssize_t i = 0; i < n; ++i) p.QValues(x.data(i, 0), q.mutable_data(i, 0));
             return out;
           },
           py::arg("X"), "Q^(s, a) (N, 4) of decision states X (N, 27), a = wait, forehand, middle, backhand")
      .def("greedy",
           [](const LspiPolicy& p, const States& X) {
             CheckStates(X);
             const py::ssize_t n = X.shape(0);
             py::array_t<int> out(n);
             auto x = X.unchecked<2>();
             auto a = out.mutable_unchecked<1>();
             double q[decision::kNumActions];
             for (py::ssize_t i = 0; i < n; ++i) {
               p.QValues(x.data(i, 0), q);
               a(i) = LspiPolicy::Greedy(q);
             }
             return out;
           },
           py::arg("X"), "The greedy action (N,) of decision states X (N, 27): argmax Q, ties to the lowest")
      .def_property_readonly("version", &LspiPolicy::version)
      .def_property_readonly("n_state", &LspiPolicy::n_state)
      .def_property_readonly("n_centres", &LspiPolicy::n_centres)
      .def_property_readonly("epsilon", &LspiPolicy::epsilon);
}

}  // namespace ttbot::bindings
