#pragma once
// Python view of parameter structs, through the same Serialize visitor that drives YAML:
// ToPyDict(config) gives a nested dict (field -> value) and FieldDocs(config) a dict of dotted
// key -> description. Setting values goes through YAML text so that every check of the loader
// (unknown key, type, range) applies to Python callers too.

#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <string>

#include "common/enum_names.h"
#include "common/serialize.h"
#include "common/yaml_archive.h"

namespace ttbot::bindings {

class PyDictWriter {
 public:
  explicit PyDictWriter(pybind11::dict* out) : out_(out) {}
  template <typename T>
  void Visit(const char* name, T* value, const char*, common::Limits = {}) {
    (*out_)[name] = Convert(*value);
  }
  template <typename T>
  static pybind11::object Convert(T& v) {
    if constexpr (common::IsSerializable<T>::value) {
      pybind11::dict d;
      PyDictWriter w(&d);
      v.Serialize(&w);
      return std::move(d);
    } else if constexpr (common::IsStdArray<T>::value || common::IsStdVector<T>::value) {
      pybind11::list l;
      for (auto& e : v) l.append(Convert(e));
      return std::move(l);
    } else if constexpr (common::IsNamedEnum<T>::value) {
      return pybind11::str(common::NameOf(v));
    } else {
      return pybind11::cast(v);
    }
  }

 private:
  pybind11::dict* out_;
};

/// Dotted key -> (description, lo, hi, choices) for every leaf field.
class PyDocWriter {
 public:
  PyDocWriter(pybind11::dict* out, std::string prefix) : out_(out), prefix_(std::move(prefix)) {}
  template <typename T>
  void Visit(const char* name, T* value, const char* doc, common::Limits limits = {}) {
    const std::string key = prefix_.empty() ? name : prefix_ + "." + name;
    if constexpr (common::IsSerializable<T>::value) {
      PyDocWriter sub(out_, key);
      value->Serialize(&sub);
    } else if constexpr (common::IsNamedEnum<T>::value) {
      (*out_)[key.c_str()] = pybind11::make_tuple(doc, limits.lo, limits.hi, common::NamesOf<T>());
    } else {
      (*out_)[key.c_str()] = pybind11::make_tuple(doc, limits.lo, limits.hi, limits.choices);
    }
  }

 private:
  pybind11::dict* out_;
  std::string prefix_;
};

template <typename T>
pybind11::dict ToPyDict(T config) {
  return pybind11::reinterpret_borrow<pybind11::dict>(PyDictWriter::Convert(config));
}

template <typename T>
pybind11::dict FieldDocs(T config) {
  pybind11::dict d;
  PyDocWriter w(&d, "");
  config.Serialize(&w);
  return d;
}

/// A parameter struct from Python: None (the defaults), a dict or YAML text, merged over the
/// defaults with every check of the loader; errors name `what` and the key (ConfigError). A
/// dict goes through JSON, which is YAML, so dict and text get the same checks.
template <typename T>
T ConfigFromPy(const pybind11::object& obj, const char* what) {
  T c;
  if (obj.is_none()) return c;
  const std::string text = pybind11::isinstance<pybind11::dict>(obj)
                               ? pybind11::module_::import("json").attr("dumps")(obj).cast<std::string>()
                               : obj.cast<std::string>();
  if (!text.empty()) common::LoadYamlString(text, what, &c);
  return c;
}

}  // namespace ttbot::bindings
