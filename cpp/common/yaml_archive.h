#pragma once
// YAML loading and printing of parameter structs through their `Serialize` visitor.
//
// LoadYamlFile(path, &config) merges a YAML document over the struct's defaults. Every key must
// name a field (an unknown key is an error), every value must have the field's type and lie in
// its Limits. Errors throw ConfigError whose message names the file and the dotted key path,
// e.g. `config.yaml: world.ball.k_drag: 7 is out of range [0, 1]`. A struct with a
// `Check() const` (invariants across its fields) is checked once read; its error names the
// struct's path, e.g. `config.yaml: world.launcher: speed_spread exceeds speed_mean`.

#include <yaml-cpp/yaml.h>

#include <cmath>
#include <set>
#include <sstream>
#include <stdexcept>
#include <string>

#include "common/enum_names.h"
#include "common/serialize.h"

namespace ttbot::common {

class ConfigError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

namespace internal {
std::string FormatNumber(double v);
}

/// Reads a YAML mapping into a struct, field by field (merge over defaults).
class YamlReader {
 public:
  YamlReader(YAML::Node node, std::string source, std::string prefix = "")
      : node_(std::move(node)), source_(std::move(source)), prefix_(std::move(prefix)) {}

  template <typename T>
  void Visit(const char* name, T* value, const char* /*doc*/, Limits limits = {}) {
    seen_.insert(name);
    if (!node_.IsMap()) return;
    const YAML::Node child = node_[name];
    if (!child) return;
    Read(child, Path(name), value, limits);
  }

  /// Throws if the mapping holds a key that no Visit call named, a key twice (YAML forbids it,
  /// yaml-cpp lets it through and Visit would read the first), or a key that is not a name.
  void CheckNoUnknownKeys() const {
    if (!node_ || node_.IsNull()) return;
    const std::string here = prefix_.empty() ? "<root>" : prefix_;
    if (!node_.IsMap()) Fail(here, "expected a mapping");
    std::set<std::string> keys;
    for (const auto& kv : node_) {
      if (!kv.first.IsScalar()) Fail(here, "a key is not a name (a list, a mapping or null)");
      const std::string& key = kv.first.Scalar();
      if (key.empty()) Fail(here, "an empty key");
      if (!keys.insert(key).second) Fail(Path(key.c_str()), "duplicate key");
      if (!seen_.count(key)) Fail(Path(key.c_str()), "unknown key");
    }
  }

  template <typename T>
  static void ReadStruct(const YAML::Node& node, const std::string& source, const std::string& prefix, T* value) {
    YamlReader sub(node, source, prefix);
    value->Serialize(&sub);
    sub.CheckNoUnknownKeys();
    if constexpr (HasCheck<T>::value) {
      try {
        value->Check();
      } catch (const std::invalid_argument& e) {
        throw ConfigError(source + ": " + (prefix.empty() ? "<root>" : prefix) + ": " + e.what());
      }
    }
  }

 private:
  std::string Path(const char* name) const { return prefix_.empty() ? name : prefix_ + "." + name; }

  [[noreturn]] void Fail(const std::string& path, const std::string& what) const {
    throw ConfigError(source_ + ": " + path + ": " + what);
  }

  template <typename T>
  void Read(const YAML::Node& n, const std::string& path, T* value, const Limits& limits) {
    if constexpr (IsSerializable<T>::value) {
      if (!n.IsMap()) Fail(path, "expected a mapping");
      ReadStruct(n, source_, path, value);
    } else if constexpr (IsStdArray<T>::value) {
      if (!n.IsSequence() || n.size() != value->size())
        Fail(path, "expected a list of " + std::to_string(value->size()) + " values");
      for (std::size_t i = 0; i < value->size(); ++i)
        Read(n[i], path + "[" + std::to_string(i) + "]", &(*value)[i], limits);
    } else if constexpr (IsStdVector<T>::value) {
      if (!n.IsSequence()) Fail(path, "expected a list");
      value->assign(n.size(), typename T::value_type{});
      for (std::size_t i = 0; i < n.size(); ++i)
        Read(n[i], path + "[" + std::to_string(i) + "]", &(*value)[i], limits);
    } else if constexpr (std::is_same_v<T, bool>) {
      if (!n.IsScalar()) Fail(path, "expected true or false");
      try { *value = n.as<bool>(); } catch (const YAML::Exception&) { Fail(path, "'" + n.Scalar() + "' is not a boolean"); }
    } else if constexpr (std::is_arithmetic_v<T>) {
      if (!n.IsScalar()) Fail(path, "expected a number");
      T v{};
      try { v = n.as<T>(); } catch (const YAML::Exception&) {
        Fail(path, "'" + n.Scalar() + "' is not " + (std::is_integral_v<T> ? "an integer" : "a number"));
      }
      if (std::is_floating_point_v<T> && !std::isfinite(static_cast<double>(v))) Fail(path, "must be finite");
      if (static_cast<double>(v) < limits.lo || static_cast<double>(v) > limits.hi)
        Fail(path, n.Scalar() + " is out of range [" + internal::FormatNumber(limits.lo) + ", " +
                       internal::FormatNumber(limits.hi) + "]");
      *value = v;
    } else if constexpr (IsNamedEnum<T>::value) {
      if (!n.IsScalar()) Fail(path, "expected a name");
      if (!ParseName(n.Scalar(), value)) {
        std::string all;
        for (const auto& c : NamesOf<T>()) all += (all.empty() ? "" : ", ") + c;
        Fail(path, "'" + n.Scalar() + "' is not one of {" + all + "}");
      }
    } else if constexpr (std::is_same_v<T, std::string>) {
      if (!n.IsScalar()) Fail(path, "expected a string");
      const std::string s = n.Scalar();
      if (!limits.choices.empty()) {
        bool ok = false;
        std::string all;
        for (const auto& c : limits.choices) { ok |= (c == s); all += (all.empty() ? "" : ", ") + c; }
        if (!ok) Fail(path, "'" + s + "' is not one of {" + all + "}");
      }
      *value = s;
    } else {
      static_assert(sizeof(T) == 0, "YamlReader: unsupported field type");
    }
  }

  YAML::Node node_;
  std::string source_;
  std::string prefix_;
  std::set<std::string> seen_;
};

/// Writes a struct as block YAML, each field preceded by its description as a comment; the
/// output loads back to the same values (numbers print with round-trip precision).
class YamlWriter {
 public:
  YamlWriter(std::ostringstream* out, int indent, bool comments) : out_(out), indent_(indent), comments_(comments) {}

  template <typename T>
  void Visit(const char* name, T* value, const char* doc, Limits = {}) {
    const std::string pad(indent_, ' ');
    if (comments_ && doc && *doc) *out_ << pad << "# " << doc << "\n";
    *out_ << pad << name << ":";
    WriteValue(*value, indent_ + 2, comments_);
  }

  /// Writes `v` after a key (or a "-"): scalars and flat lists on the same line, mappings and
  /// lists of mappings on the following lines at `indent`.
  template <typename T>
  void WriteValue(T& v, int indent, bool comments) {
    if constexpr (IsSerializable<T>::value) {
      *out_ << "\n";
      YamlWriter sub(out_, indent, comments);
      v.Serialize(&sub);
    } else if constexpr (IsStdArray<T>::value || IsStdVector<T>::value) {
      using E = typename T::value_type;
      if constexpr (IsSerializable<E>::value) {
        if (v.empty()) { *out_ << " []\n"; return; }
        *out_ << "\n";
        bool first = true;
        for (auto& e : v) {
          *out_ << std::string(indent, ' ') << "-";
          WriteValue(e, indent + 2, comments && first);  // describe the fields once
          first = false;
        }
      } else {
        *out_ << " " << Flow(v) << "\n";
      }
    } else {
      *out_ << " " << Scalar(v) << "\n";
    }
  }

 private:
  /// A scalar, or a list (of lists ...) of scalars in flow style: [1, 2] or [[1, 2], [3, 4]].
  template <typename T>
  static std::string Flow(const T& v) {
    if constexpr (IsStdArray<T>::value || IsStdVector<T>::value) {
      std::string s = "[";
      for (std::size_t i = 0; i < v.size(); ++i) s += (i ? ", " : "") + Flow(v[i]);
      return s + "]";
    } else {
      return Scalar(v);
    }
  }

  template <typename T>
  static std::string Scalar(const T& v) {
    static_assert(std::is_arithmetic_v<T> || std::is_same_v<T, std::string> || IsNamedEnum<T>::value,
                  "YamlWriter: unsupported scalar type");
    if constexpr (IsNamedEnum<T>::value) {
      return Scalar(std::string(NameOf(v)));
    } else if constexpr (std::is_same_v<T, bool>) {
      return v ? "true" : "false";
    } else if constexpr (std::is_floating_point_v<T>) {
      return internal::FormatNumber(v);
    } else if constexpr (std::is_arithmetic_v<T>) {
      return std::to_string(v);
    } else {
      std::string q = "\"";
      for (char c : v) q += (c == '"' || c == '\\') ? std::string("\\") + c : std::string(1, c);
      return q + "\"";
    }
  }

  std::ostringstream* out_;
  int indent_;
  bool comments_;
};

/// Merges the YAML file over `*config`'s current values. Throws ConfigError.
template <typename T>
void LoadYamlFile(const std::string& path, T* config) {
  YAML::Node root;
  try {
    root = YAML::LoadFile(path);
  } catch (const YAML::BadFile&) {
    throw ConfigError(path + ": cannot open the file");
  } catch (const YAML::Exception& e) {
    throw ConfigError(path + ": YAML syntax error: " + e.what());
  }
  YamlReader::ReadStruct(root, path, "", config);
}

/// Same, from YAML text; `source` names it in error messages.
template <typename T>
void LoadYamlString(const std::string& text, const std::string& source, T* config) {
  YAML::Node root;
  try {
    root = YAML::Load(text);
  } catch (const YAML::Exception& e) {
    throw ConfigError(source + ": YAML syntax error: " + e.what());
  }
  YamlReader::ReadStruct(root, source, "", config);
}

/// The struct as commented YAML (comments = false: values only).
template <typename T>
std::string ToYaml(const T& config, bool comments = true) {
  std::ostringstream out;
  YamlWriter w(&out, 0, comments);
  T copy = config;  // Serialize takes non-const pointers
  copy.Serialize(&w);
  return out.str();
}

}  // namespace ttbot::common
