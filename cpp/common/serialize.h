#pragma once
// Parameters are plain structs with defaults and one `Serialize` visitor listing their fields:
//
//   struct PdGains {
//     double kp = 200.0;
//     template <class Archive> void Serialize(Archive* a) {
//       a->Visit("kp", &kp, "proportional gain [N m/rad]", Limits::AtLeast(0));
//     }
//   };
//
// That one list drives YAML loading (cpp/common/yaml_archive.h), YAML printing and the Python
// view (cpp/bindings/config_py.cc). No other list of field names exists anywhere.

#include <array>
#include <limits>
#include <string>
#include <type_traits>
#include <utility>
#include <vector>

namespace ttbot::common {

/// Admissible values of a field: a closed numeric interval, or a set of strings.
struct Limits {
  double lo = -std::numeric_limits<double>::infinity();
  double hi = std::numeric_limits<double>::infinity();
  std::vector<std::string> choices;  ///< for strings; empty = any string

  static Limits None() { return {}; }
  static Limits Range(double lo, double hi) { return {lo, hi, {}}; }
  static Limits AtLeast(double lo) { return {lo, std::numeric_limits<double>::infinity(), {}}; }
  static Limits Positive() { return {std::numeric_limits<double>::min(), std::numeric_limits<double>::infinity(), {}}; }
  static Limits OneOf(std::vector<std::string> c) { return {-std::numeric_limits<double>::infinity(), std::numeric_limits<double>::infinity(), std::move(c)}; }
};

/// True for types that list their fields through a `Serialize(Archive*)` member.
template <typename T, typename = void>
struct IsSerializable : std::false_type {};
struct ProbeArchive {
  template <typename U> void Visit(const char*, U*, const char*, Limits = {}) {}
};
template <typename T>
struct IsSerializable<T, std::void_t<decltype(std::declval<T&>().Serialize(static_cast<ProbeArchive*>(nullptr)))>>
    : std::true_type {};

/// True for structs with a `void Check() const` for invariants across fields (throws
/// std::invalid_argument); the YAML loader calls it after reading the struct.
template <typename T, typename = void>
struct HasCheck : std::false_type {};
template <typename T>
struct HasCheck<T, std::void_t<decltype(std::declval<const T&>().Check())>> : std::true_type {};

template <typename T> struct IsStdArray : std::false_type {};
template <typename T, std::size_t N> struct IsStdArray<std::array<T, N>> : std::true_type {};
template <typename T> struct IsStdVector : std::false_type {};
template <typename T, typename A> struct IsStdVector<std::vector<T, A>> : std::true_type {};

}  // namespace ttbot::common
