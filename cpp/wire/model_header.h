#pragma once
// The header every model message starts with (msgs/*_model_t.lcm):
//
//   int64_t utime; int8_t kind; int64_t version; int64_t checksum;   // then the kind's payload
//
// LCM encodes a message as its 8-byte type fingerprint followed by its fields, big-endian, in
// order; so these four sit at fixed offsets of every model message, and the listener reads
// them — and the payload's leading length fields — straight from the received bytes, before
// any decoding. That is what keeps a message that declares a huge array from making LCM's
// decoder allocate it (lcm-gen's decode resizes a vector to its declared length first and
// checks the buffer after).

#include <cstddef>
#include <cstdint>

namespace ttbot::wire {

struct ModelHeader {
  uint64_t fingerprint = 0;  ///< LCM type hash (the message type)
  int64_t utime = 0;
  int8_t kind = 0;
  int64_t version = 0;
  int64_t checksum = 0;
};

/// Bytes before the payload: fingerprint, utime, kind, version, checksum.
inline constexpr std::size_t kModelHeaderBytes = 8 + 8 + 1 + 8 + 8;

/// Reads the header from an encoded model message. False if it is shorter than the header.
bool PeekModelHeader(const uint8_t* data, std::size_t size, ModelHeader* header);

/// Big-endian integers of LCM's encoding at byte `offset` (the caller checks the size).
int64_t PeekInt64(const uint8_t* data, std::size_t offset);
int32_t PeekInt32(const uint8_t* data, std::size_t offset);

}  // namespace ttbot::wire
