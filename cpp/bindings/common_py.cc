#include <pybind11/pybind11.h>

namespace ttbot::bindings {
void InitCommon(pybind11::module_& m) {}
}  // namespace ttbot::bindings
