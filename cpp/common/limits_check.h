#pragma once
// Checks a parameter struct that did not come from YAML (e.g. decoded from the wire) the way
// the YAML loader checks one (yaml_archive.h): every number finite and within its field's
// Limits, every string one of its choices, then the struct's own Check() (invariants across
// fields). Throws std::invalid_argument naming the dotted field, e.g.
// `alpha[3]: nan is not finite` or `window_px: 1000 is out of range [4, 256]`.

#include <cmath>
#include <stdexcept>
#include <string>
#include <type_traits>

#include "common/serialize.h"

namespace ttbot::common {

namespace internal {
std::string FormatNumber(double v);
}

class LimitsChecker {
 public:
  explicit LimitsChecker(std::string prefix = "") : prefix_(std::move(prefix)) {}

  template <typename T>
  void Visit(const char* name, T* value, const char* /*doc*/, Limits limits = {}) {
    Check(prefix_.empty() ? std::string(name) : prefix_ + "." + name, *value, limits);
  }

  template <typename T>
  static void CheckStruct(const std::string& prefix, T* value) {
    LimitsChecker sub(prefix);
    value->Serialize(&sub);
    if constexpr (HasCheck<T>::value) value->Check();
  }

 private:
  template <typename T>
  void Check(const std::string& path, T& v, const Limits& limits) {
    if constexpr (IsSerializable<T>::value) {
      CheckStruct(path, &v);
    } else if constexpr (IsStdArray<T>::value || IsStdVector<T>::value) {
      for (std::size_t i = 0; i < v.size(); ++i) Check(path + "[" + std::to_string(i) + "]", v[i], limits);
    } else if constexpr (std::is_same_v<T, bool>) {
    } else if constexpr (std::is_arithmetic_v<T>) {
      const double d = static_cast<double>(v);
      if (!std::isfinite(d)) throw std::invalid_argument(path + ": " + internal::FormatNumber(d) + " is not finite");
      if (d < limits.lo || d > limits.hi)
        throw std::invalid_argument(path + ": " + internal::FormatNumber(d) + " is out of range [" +
                                    internal::FormatNumber(limits.lo) + ", " + internal::FormatNumber(limits.hi) + "]");
    } else if constexpr (std::is_same_v<T, std::string>) {
      if (limits.choices.empty()) return;
      for (const auto& c : limits.choices)
        if (c == v) return;
      throw std::invalid_argument(path + ": '" + v + "' is not an allowed value");
    } else {
      static_assert(sizeof(T) == 0, "LimitsChecker: unsupported field type");
    }
  }

  std::string prefix_;
};

/// Throws std::invalid_argument naming the first field that the YAML loader would refuse.
template <typename T>
void CheckLimits(const T& value) {
  T copy = value;  // Serialize takes non-const pointers
  LimitsChecker::CheckStruct("", &copy);
}

}  // namespace ttbot::common
