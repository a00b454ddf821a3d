#include "wire/model_checksum.h"

#include <array>
#include <cstring>

namespace ttbot::wire {
namespace {

constexpr std::array<uint32_t, 256> MakeTable() {
  std::array<uint32_t, 256> t{};
  for (uint32_t i = 0; i < 256; ++i) {
    uint32_t c = i;
    for (int k = 0; k < 8; ++k) c = (c & 1u) ? 0xEDB88320u ^ (c >> 1) : c >> 1;
    t[i] = c;
  }
  return t;
}
constexpr std::array<uint32_t, 256> kTable = MakeTable();

}  // namespace

void ModelChecksum::Bytes(const void* data, std::size_t n) {
  const auto* p = static_cast<const uint8_t*>(data);
  for (std::size_t i = 0; i < n; ++i) crc_ = kTable[(crc_ ^ p[i]) & 0xFFu] ^ (crc_ >> 8);
}

void ModelChecksum::Int8(int8_t v) {
  const uint8_t b = static_cast<uint8_t>(v);
  Bytes(&b, 1);
}

void ModelChecksum::Int32(int32_t v) {
  const uint32_t u = static_cast<uint32_t>(v);
  const uint8_t b[4] = {static_cast<uint8_t>(u), static_cast<uint8_t>(u >> 8), static_cast<uint8_t>(u >> 16),
                        static_cast<uint8_t>(u >> 24)};
  Bytes(b, 4);
}

void ModelChecksum::Double(double v) {
  uint64_t u;
  std::memcpy(&u, &v, sizeof u);
  uint8_t b[8];
  for (int k = 0; k < 8; ++k) b[k] = static_cast<uint8_t>(u >> (8 * k));
  Bytes(b, 8);
}

uint32_t Crc32(const void* data, std::size_t n) {
  ModelChecksum c;
  c.Bytes(data, n);
  return c.value();
}

}  // namespace ttbot::wire
