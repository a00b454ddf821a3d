#pragma once
// The canonical payload bytes of a model message written out from their definition
// (wire/model_checksum.h), independently of ModelChecksum: the reference of the checksum tests.

#include <cstdint>
#include <cstring>
#include <vector>

namespace ttbot::test_support {

struct Canonical {
  std::vector<uint8_t> bytes;
  void Int8(int8_t v) { bytes.push_back(static_cast<uint8_t>(v)); }
  void Int32(int32_t v) {
    for (int k = 0; k < 4; ++k) bytes.push_back(static_cast<uint8_t>(static_cast<uint32_t>(v) >> (8 * k)));
  }
  void Double(double v) {
    uint64_t u;
    std::memcpy(&u, &v, 8);
    for (int k = 0; k < 8; ++k) bytes.push_back(static_cast<uint8_t>(u >> (8 * k)));
  }
  void Doubles(const std::vector<double>& v) {
    for (double x : v) Double(x);
  }
  void Rows(const std::vector<std::vector<double>>& m) {
    for (const auto& r : m) Doubles(r);
  }
};

}  // namespace ttbot::test_support
