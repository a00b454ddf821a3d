#include <pybind11/pybind11.h>

namespace ttbot::bindings {
void InitRt(pybind11::module_& m) {}
}  // namespace ttbot::bindings
