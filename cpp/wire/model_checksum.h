#pragma once
// The checksum every model message carries (msgs/*_model_t.lcm, field `checksum`): CRC-32 of
// the payload's canonical bytes.
//
// Canonical bytes: the payload fields (every field after `checksum`), in message order;
// integers as little-endian two's complement of their LCM width (int8_t: 1 byte, int32_t: 4
// bytes), doubles as little-endian IEEE-754 binary64 (NaNs keep their bits), arrays row-major,
// their length fields included. LCM's own encoding is big-endian and carries the header; this form is independent
// of both, so a job can compute it from its own arrays (python/ttbot/models.py does, with
// struct.pack('<...') and zlib.crc32; tests/python/test_models.py checks that the two agree).
//
// CRC-32 is the IEEE 802.3 / zlib one (reflected polynomial 0xEDB88320, initial and final
// XOR 0xFFFFFFFF; "123456789" -> 0xCBF43926). It guards against a corrupted or mixed-up payload,
// not against an adversary.

#include <cstddef>
#include <cstdint>

namespace ttbot::wire {

/// Incremental CRC-32 over canonical bytes. Allocation-free.
class ModelChecksum {
 public:
  void Bytes(const void* data, std::size_t n);
  void Int8(int8_t v);
  void Int32(int32_t v);
  void Double(double v);
  template <class It>
  void Doubles(It first, It last) {
    for (; first != last; ++first) Double(*first);
  }
  /// The CRC-32 of everything added so far, in [0, 2^32).
  uint32_t value() const { return ~crc_; }

 private:
  uint32_t crc_ = 0xFFFFFFFFu;
};

/// CRC-32 of a byte string (the same function, for tests and one-off uses).
uint32_t Crc32(const void* data, std::size_t n);

}  // namespace ttbot::wire
