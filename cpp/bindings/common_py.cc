#include <pybind11/pybind11.h>

#include "common/yaml_archive.h"

namespace ttbot::bindings {

void InitCommon(pybind11::module_& m) {
  // ConfigError reaches Python as ttbot._core.ConfigError (a ValueError); its message names the
  // file and the dotted key.
  pybind11::register_exception<common::ConfigError>(m, "ConfigError", PyExc_ValueError);
}

}  // namespace ttbot::bindings
