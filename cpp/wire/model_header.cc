#include "wire/model_header.h"

namespace ttbot::wire {

int64_t PeekInt64(const uint8_t* data, std::size_t offset) {
  uint64_t v = 0;
  for (int k = 0; k < 8; ++k) v = (v << 8) | data[offset + k];
  return static_cast<int64_t>(v);
}

int32_t PeekInt32(const uint8_t* data, std::size_t offset) {
  uint32_t v = 0;
  for (int k = 0; k < 4; ++k) v = (v << 8) | data[offset + k];
  return static_cast<int32_t>(v);
}

bool PeekModelHeader(const uint8_t* data, std::size_t size, ModelHeader* h) {
  if (size < kModelHeaderBytes) return false;
  h->fingerprint = static_cast<uint64_t>(PeekInt64(data, 0));
  h->utime = PeekInt64(data, 8);
  h->kind = static_cast<int8_t>(data[16]);
  h->version = PeekInt64(data, 17);
  h->checksum = PeekInt64(data, 25);
  return true;
}

}  // namespace ttbot::wire
