#include <pybind11/pybind11.h>

namespace ttbot::bindings {
void InitWorld(pybind11::module_& m) {}
}  // namespace ttbot::bindings
