// The model checksum (wire/model_checksum.h): CRC-32 against its published check value and
// zlib's, the canonical little-endian forms of int32 and double, and incremental = one shot.
#include "wire/model_checksum.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <string>

namespace ttbot::wire {
namespace {

TEST(ModelChecksum, Crc32CheckValues) {
  const std::string s = "123456789";
  EXPECT_EQ(Crc32(s.data(), s.size()), 0xCBF43926u);  // the CRC-32/ISO-HDLC check value
  EXPECT_EQ(Crc32("", 0), 0u);
  const std::string fox = "The quick brown fox jumps over the lazy dog";
  EXPECT_EQ(Crc32(fox.data(), fox.size()), 0x414FA339u);  // zlib.crc32 of the same bytes
}

TEST(ModelChecksum, CanonicalFormIsLittleEndian) {
  ModelChecksum a;
  a.Int32(-2);
  a.Double(1.5);
  const uint8_t bytes[] = {0xFE, 0xFF, 0xFF, 0xFF, 0, 0, 0, 0, 0, 0, 0xF8, 0x3F};  // -2, then 1.5 = 0x3FF8000000000000
  EXPECT_EQ(a.value(), Crc32(bytes, sizeof bytes));
  ModelChecksum b;  // piecewise = at once
  b.Bytes(bytes, 5);
  b.Bytes(bytes + 5, sizeof bytes - 5);
  EXPECT_EQ(b.value(), a.value());
  ModelChecksum c;  // one bit flipped anywhere changes it
  c.Int32(-2);
  c.Double(std::nextafter(1.5, 2.0));
  EXPECT_NE(c.value(), a.value());
}

}  // namespace
}  // namespace ttbot::wire
