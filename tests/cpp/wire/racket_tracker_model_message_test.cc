// The racket tracker's model on the wire (wire/racket_tracker_model_message.h): the shipped
// model goes out and comes back equal; each kind of bad message is refused with its reason —
// NaN, a value out of range, inconsistent sizes, a declared bin count that does not match the
// bytes, trailing bytes, a bad checksum — and a message that declares a huge (or negative) bin
// count is refused before anything is allocated for it.
#include "wire/racket_tracker_model_message.h"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <string>
#include <vector>

#include "support/allocation_counter.h"
#include "wire/model_header.h"

namespace ttbot::wire {
namespace {

perception::RacketTrackerModel Shipped() {
  return perception::LoadRacketTrackerModel(perception::DefaultRacketTrackerModelPath());
}

std::vector<uint8_t> Encode(const ttbot_msgs::racket_tracker_model_t& m) {
  std::vector<uint8_t> b(m.getEncodedSize());
  EXPECT_EQ(m.encode(b.data(), 0, static_cast<int>(b.size())), static_cast<int>(b.size()));
  return b;
}

// Decodes; returns the refusal reason ("" when accepted).
std::string Refusal(const std::vector<uint8_t>& bytes, perception::RacketTrackerModel* out = nullptr) {
  perception::RacketTrackerModel m;
  std::string reason;
  const bool ok = DecodeRacketTrackerModel(bytes.data(), bytes.size(), &m, &reason);
  if (ok && out) *out = m;
  EXPECT_EQ(ok, reason.empty()) << reason;
  return reason;
}

// A message whose checksum is right for its (possibly bad) payload.
std::vector<uint8_t> Resealed(ttbot_msgs::racket_tracker_model_t m) {
  m.checksum = RacketTrackerModelChecksum(m);
  return Encode(m);
}

TEST(RacketTrackerModelMessage, ShippedModelRoundTrips) {
  const perception::RacketTrackerModel model = Shipped();
  const auto msg = RacketTrackerModelMessage(model, 42, 1000);
  EXPECT_EQ(msg.version, 42);
  EXPECT_EQ(msg.n_bins, model.bins());
  ModelHeader h;
  const auto bytes = Encode(msg);
  ASSERT_TRUE(PeekModelHeader(bytes.data(), bytes.size(), &h));
  EXPECT_EQ(h.fingerprint, static_cast<uint64_t>(ttbot_msgs::racket_tracker_model_t::getHash()));
  EXPECT_EQ(h.utime, 1000);
  EXPECT_EQ(h.version, 42);
  EXPECT_EQ(h.checksum, msg.checksum);
  EXPECT_GE(h.checksum, 0);
  EXPECT_LT(h.checksum, int64_t{1} << 32);
  perception::RacketTrackerModel back;
  ASSERT_EQ(Refusal(bytes, &back), "");
  EXPECT_EQ(back.palette, model.palette);
  EXPECT_EQ(back.alpha, model.alpha);
  EXPECT_EQ(back.beta, model.beta);
  EXPECT_EQ(back.window_px, model.window_px);
  EXPECT_EQ(back.colour_threshold, model.colour_threshold);
  EXPECT_LE(bytes.size(), RacketTrackerModelMaxBytes());
}

TEST(RacketTrackerModelMessage, BadValuesAreRefusedWithTheField) {
  const auto good = RacketTrackerModelMessage(Shipped(), 1, 0);
  auto nan = good;
  nan.alpha[3] = std::numeric_limits<double>::quiet_NaN();
  EXPECT_EQ(Refusal(Resealed(nan)), "invalid model: alpha[3]: nan is not finite");
  auto inf = good;
  inf.beta[1] = -std::numeric_limits<double>::infinity();
  EXPECT_EQ(Refusal(Resealed(inf)), "invalid model: beta[1]: -inf is not finite");
  auto range = good;
  range.window_px = 1000;
  EXPECT_EQ(Refusal(Resealed(range)), "invalid model: window_px: 1000 is out of range [4, 256]");
  auto sv = good;
  sv.palette[2][1] = 1.5;  // saturation
  EXPECT_EQ(Refusal(Resealed(sv)), "invalid model: palette[2]: s and v must lie in [0, 1]");
  auto grid = good;
  grid.step_px = 5;  // 32 px windows on a 5 px grid
  EXPECT_EQ(Refusal(Resealed(grid)), "invalid model: window_px: must be a multiple of step_px");
}

TEST(RacketTrackerModelMessage, SizesThatDoNotMatchTheBytesAreRefused) {
  const auto good = RacketTrackerModelMessage(Shipped(), 1, 0);
  const auto bytes = Encode(good);
  // Truncated body: the right fingerprint and header, the end missing.
  EXPECT_NE(Refusal({bytes.begin(), bytes.end() - 9}).find("undecodable"), std::string::npos);
  EXPECT_NE(Refusal({bytes.begin(), bytes.begin() + 20}).find("truncated"), std::string::npos);
  // Trailing bytes.
  auto longer = bytes;
  longer.push_back(0);
  EXPECT_EQ(Refusal(longer), "malformed: 1 bytes after the end of the message");
  // A bin count that claims more bins than the message holds.
  auto claims_more = bytes;
  claims_more[kModelHeaderBytes + 3] += 1;  // n_bins + 1 (big-endian low byte)
  EXPECT_NE(Refusal(claims_more).find("undecodable"), std::string::npos);
  // Fewer bins than declared cannot be encoded; one bin fewer than the palette has can.
  auto fewer = good;
  fewer.n_bins -= 1;
  fewer.palette.pop_back();
  fewer.alpha.pop_back();
  EXPECT_EQ(Refusal(Resealed(fewer)), "");  // a consistent smaller model is a valid one
}

TEST(RacketTrackerModelMessage, BadChecksumIsRefused) {
  auto m = RacketTrackerModelMessage(Shipped(), 1, 0);
  m.checksum ^= 0x10;
  const std::string r = Refusal(Encode(m));
  EXPECT_NE(r.find("checksum"), std::string::npos) << r;
  EXPECT_NE(r.find("does not match"), std::string::npos) << r;
  // A payload changed after sealing: the same.
  auto changed = RacketTrackerModelMessage(Shipped(), 1, 0);
  changed.alpha[0] += 1e-12;
  EXPECT_NE(Refusal(Encode(changed)).find("checksum"), std::string::npos);
}

TEST(RacketTrackerModelMessage, HugeDeclaredSizesAreRefusedWithoutAllocating) {
  // A small message (header + bin count + a few bytes) declaring 2^31 − 1 or −1 bins: LCM's
  // decoder would resize the palette to the declared count first (48 GB).
  auto bytes = Encode(RacketTrackerModelMessage(Shipped(), 1, 0));
  bytes.resize(kModelHeaderBytes + 64);
  for (const int32_t declared : {std::numeric_limits<int32_t>::max(), -1, 0, 256}) {
    const uint32_t u = static_cast<uint32_t>(declared);
    for (int k = 0; k < 4; ++k) bytes[kModelHeaderBytes + k] = static_cast<uint8_t>(u >> (24 - 8 * k));
    perception::RacketTrackerModel m;
    std::string reason;
    reason.reserve(256);
    const long before = ttbot::test_support::Allocations();
    EXPECT_FALSE(DecodeRacketTrackerModel(bytes.data(), bytes.size(), &m, &reason));
    const long allocations = ttbot::test_support::Allocations() - before;
    EXPECT_EQ(reason, "n_bins " + std::to_string(declared) + " is out of range [1, 255]");
    EXPECT_LE(allocations, 4) << "only the reason's text";
  }
}

}  // namespace
}  // namespace ttbot::wire
