#pragma once
// Config modes are enums in the structs and names in YAML: a mode is spelled once, as a string,
// at the program's edge (YAML, Python), and compared as an enum everywhere else.
//
// An enum takes part by declaring, in its own namespace (found by argument-dependent lookup),
//
//   inline const auto& EnumNames(Mode) {
//     static constexpr std::array<common::EnumName<Mode>, 2> k = {{{Mode::kA, "a"}, {Mode::kB, "b"}}};
//     return k;
//   }
//
// The YAML reader and writer (common/yaml_archive.h) and the Python view (bindings/py_archive.h)
// then read and write the names; an unknown name is a config error listing the choices.

#include <string>
#include <type_traits>
#include <utility>
#include <vector>

namespace ttbot::common {

template <typename E>
struct EnumName {
  E value;
  const char* name;
};

template <typename T, typename = void>
struct IsNamedEnum : std::false_type {};
template <typename T>
struct IsNamedEnum<T, std::void_t<decltype(EnumNames(std::declval<T>()))>> : std::is_enum<T> {};

/// The name of `v` ("?" for a value without one).
template <typename E>
const char* NameOf(E v) {
  for (const auto& e : EnumNames(v))
    if (e.value == v) return e.name;
  return "?";
}

/// Parses a name; false when it is none of the enum's names.
template <typename E>
bool ParseName(const std::string& s, E* out) {
  for (const auto& e : EnumNames(E{}))
    if (s == e.name) {
      *out = e.value;
      return true;
    }
  return false;
}

template <typename E>
std::vector<std::string> NamesOf() {
  std::vector<std::string> v;
  for (const auto& e : EnumNames(E{})) v.push_back(e.name);
  return v;
}

}  // namespace ttbot::common
