// Loading parameter structs from YAML: merge over defaults, and errors that name the key.
#include "common/yaml_archive.h"

#include <gtest/gtest.h>

#include <array>
#include <string>

namespace ttbot::common {
namespace {

struct Inner {
  double gain = 2.0;
  std::array<double, 3> axis{0, 0, 1};
  std::array<std::array<double, 2>, 3> table{{{1, 2}, {3, 4}, {5, 6}}};
  template <class A> void Serialize(A* a) {
    a->Visit("gain", &gain, "a gain", Limits::Range(0, 10));
    a->Visit("axis", &axis, "an axis");
    a->Visit("table", &table, "a list of lists");
  }
};

struct Outer {
  int count = 3;
  bool enabled = false;
  std::string mode = "fast";
  Inner inner;
  template <class A> void Serialize(A* a) {
    a->Visit("count", &count, "a count", Limits::Range(1, 5));
    a->Visit("enabled", &enabled, "a flag");
    a->Visit("mode", &mode, "a mode", Limits::OneOf({"fast", "realtime"}));
    a->Visit("inner", &inner, "nested");
  }
};

std::string ErrorOf(const std::string& yaml) {
  Outer o;
  try {
    LoadYamlString(yaml, "test.yaml", &o);
  } catch (const ConfigError& e) {
    return e.what();
  }
  return "";
}

TEST(YamlArchive, MergesOverDefaults) {
  Outer o;
  LoadYamlString("inner:\n  gain: 7.5\ncount: 4\n", "test.yaml", &o);
  EXPECT_EQ(o.count, 4);
  EXPECT_DOUBLE_EQ(o.inner.gain, 7.5);
  EXPECT_EQ(o.mode, "fast");                 // untouched default
  EXPECT_DOUBLE_EQ(o.inner.axis[2], 1.0);    // untouched default
}

TEST(YamlArchive, ErrorsNameFileAndKey) {
  EXPECT_EQ(ErrorOf("inner:\n  gainn: 1\n"), "test.yaml: inner.gainn: unknown key");
  EXPECT_EQ(ErrorOf("count: 9\n"), "test.yaml: count: 9 is out of range [1, 5]");
  EXPECT_EQ(ErrorOf("count: 2.5\n"), "test.yaml: count: '2.5' is not an integer");
  EXPECT_EQ(ErrorOf("inner:\n  gain: abc\n"), "test.yaml: inner.gain: 'abc' is not a number");
  EXPECT_EQ(ErrorOf("enabled: maybe\n"), "test.yaml: enabled: 'maybe' is not a boolean");
  EXPECT_EQ(ErrorOf("mode: slow\n"), "test.yaml: mode: 'slow' is not one of {fast, realtime}");
  EXPECT_EQ(ErrorOf("inner:\n  axis: [1, 2]\n"), "test.yaml: inner.axis: expected a list of 3 values");
  EXPECT_EQ(ErrorOf("inner: 3\n"), "test.yaml: inner: expected a mapping");
  EXPECT_EQ(ErrorOf("inner:\n  gain: .nan\n"), "test.yaml: inner.gain: must be finite");
}

// Found by the mutated configs (tests/python/test_config_fuzz.py) and the fuzz target
// tests/fuzz/system_config_fuzz.cc: a key that is not a scalar made yaml-cpp's conversion throw
// past ConfigError (ttbot-rt aborted), and a duplicate key loaded its first value silently.
TEST(YamlArchive, KeysMustBeDistinctNames) {
  EXPECT_EQ(ErrorOf("count: 2\ncount: 4\n"), "test.yaml: count: duplicate key");
  EXPECT_EQ(ErrorOf("inner:\n  gain: 1\n  gain: 1\n"), "test.yaml: inner.gain: duplicate key");
  EXPECT_EQ(ErrorOf("? [a, b]\n: 1\n"), "test.yaml: <root>: a key is not a name (a list, a mapping or null)");
  EXPECT_EQ(ErrorOf("inner:\n  {a: 1}: 2\n"), "test.yaml: inner: a key is not a name (a list, a mapping or null)");
  EXPECT_EQ(ErrorOf("~: 1\n"), "test.yaml: <root>: a key is not a name (a list, a mapping or null)");
  EXPECT_EQ(ErrorOf("inner:\n  \"\": 1\n"), "test.yaml: inner: an empty key");
}

TEST(YamlArchive, PrintedYamlLoadsBackExactly) {
  Outer o;
  o.inner.gain = 0.1 + 0.2;  // not representable in few digits
  o.inner.axis = {1.0 / 3.0, -2e-17, 5};
  o.inner.table[1] = {0.7, -1.0 / 7.0};
  o.count = 2;
  o.mode = "realtime";
  Outer back;
  LoadYamlString(ToYaml(o), "printed", &back);
  EXPECT_EQ(back.inner.gain, o.inner.gain);
  EXPECT_EQ(back.inner.axis, o.inner.axis);
  EXPECT_EQ(back.inner.table, o.inner.table);  // nested lists print as [[a, b], ...]
  EXPECT_EQ(back.count, 2);
  EXPECT_EQ(back.mode, "realtime");
}

TEST(YamlArchive, MissingFileIsAClearError) {
  Outer o;
  try {
    LoadYamlFile("/nonexistent/ttbot.yaml", &o);
    FAIL() << "no error";
  } catch (const ConfigError& e) {
    EXPECT_EQ(std::string(e.what()), "/nonexistent/ttbot.yaml: cannot open the file");
  }
}

}  // namespace
}  // namespace ttbot::common
