#include "common/yaml_archive.h"

#include <cstdio>

namespace ttbot::common::internal {

// Shortest text that reads back to the same double, so printed configs reload exactly.
std::string FormatNumber(double v) {
  if (std::isinf(v)) return v > 0 ? "inf" : "-inf";
  char buf[40];
  for (int precision = 6; precision <= 17; ++precision) {
    std::snprintf(buf, sizeof(buf), "%.*g", precision, v);
    if (std::strtod(buf, nullptr) == v) break;
  }
  return buf;
}

}  // namespace ttbot::common::internal
