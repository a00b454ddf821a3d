// ttbot._core: the configuration of ttbot-rt and an in-process run of its loop.
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include "bindings/py_archive.h"
#include "common/yaml_archive.h"
#include "rt/system.h"

namespace py = pybind11;

namespace ttbot::bindings {
namespace {

rt::SystemConfig LoadConfig(const std::string& path, const std::string& yaml_text) {
  rt::SystemConfig c;
  if (!path.empty()) common::LoadYamlFile(path, &c);
  if (!yaml_text.empty()) common::LoadYamlString(yaml_text, "<overrides>", &c);
  return c;
}

}  // namespace

void InitRt(py::module_& m) {
  m.def("default_config", [] { return ToPyDict(rt::SystemConfig{}); },
        "The built-in defaults of ttbot-rt's configuration, as a nested dict.");
  m.def("load_config", [](const std::string& path, const std::string& overrides) {
        return ToPyDict(LoadConfig(path, overrides)); },
        py::arg("path") = "", py::arg("overrides") = "",
        "Loads a YAML file (and YAML override text) over the defaults, with every check of ttbot-rt;\n"
        "raises ConfigError naming the file and key. Returns the nested dict.");
  m.def("config_yaml", [](const std::string& path, const std::string& overrides) {
        return common::ToYaml(LoadConfig(path, overrides)); },
        py::arg("path") = "", py::arg("overrides") = "",
        "The merged configuration as commented YAML (what `ttbot config show` prints).");
  m.def("config_fields", [] { return FieldDocs(rt::SystemConfig{}); },
        "Dotted key -> (description, lower bound, upper bound, allowed strings) for every field.");
  m.def(
      "run_system",
      [](const std::string& path, const std::string& overrides, const std::string& log_path) {
        const rt::SystemConfig config = LoadConfig(path, overrides);
        if (!(config.executive.duration_s > 0))
          throw std::invalid_argument("run_system: executive.duration_s must be > 0 (it would never return)");
        py::gil_scoped_release release;
        rt::RunOptions options;
        options.log_path = log_path;
        rt::System system(config, options);
        system.Run(nullptr);
        return system.SummaryJson();
      },
      py::arg("path") = "", py::arg("overrides") = "", py::arg("log_path") = "",
      "Runs ttbot-rt's loop in this process (same code as the binary) for executive.duration_s,\n"
      "which must be > 0; returns the summary JSON text.");
}

}  // namespace ttbot::bindings
