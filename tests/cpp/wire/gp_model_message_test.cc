// The GP target predictor's model on the wire and on disk (wire/gp_model_message.h): a model
// goes out and comes back equal, its checksum is the CRC-32 of canonical bytes written out here
// field by field; the encoded size formula is LCM's; each kind of bad message is refused with a
// reason naming the field — wrong n_inputs, NaN in a length scale, a bad checksum, a truncated
// message, block_of out of range, an empty block, ... — and a message declaring a huge array is
// refused before anything is allocated for it; a model file loads through the same checks.
#include "wire/gp_model_message.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <limits>
#include <string>
#include <vector>

#include "support/allocation_counter.h"
#include "support/canonical_bytes.h"
#include "support/random_gp_model.h"
#include "wire/model_checksum.h"
#include "wire/model_fields.h"
#include "wire/model_header.h"

namespace ttbot::wire {
namespace {

using Msg = ttbot_msgs::gp_target_model_t;

prediction::GpTargetModel Model() {
  test_support::RandomGpOptions o;
  o.n = 40;
  o.n_inducing = 6;
  o.n_blocks = 4;
  o.var_bins = 3;
  return test_support::RandomGpModel(o);
}

// Decodes; returns the refusal reason ("" when accepted).
std::string Refusal(const std::vector<uint8_t>& bytes, prediction::GpTargetModel* out = nullptr) {
  prediction::GpTargetModel m;
  std::string reason;
  const bool ok = DecodeGpModel(bytes.data(), bytes.size(), &m, &reason);
  if (ok && out) *out = m;
  EXPECT_EQ(ok, reason.empty()) << reason;
  return reason;
}

// A message whose checksum is right for its (possibly bad) payload.
std::vector<uint8_t> Resealed(Msg m) {
  m.checksum = GpModelChecksum(m);
  return EncodeGpModel(m);
}

using test_support::Canonical;

TEST(GpModelMessage, RoundTripsAndItsChecksumIsTheCanonicalBytesCrc) {
  const prediction::GpTargetModel model = Model();
  const Msg msg = GpModelMessage(model, 77, 1234);
  const std::vector<uint8_t> bytes = EncodeGpModel(msg);
  EXPECT_EQ(bytes.size(), GpModelEncodedBytes(15, 40, 6, 4, 3));
  ModelHeader h;
  ASSERT_TRUE(PeekModelHeader(bytes.data(), bytes.size(), &h));
  EXPECT_EQ(h.version, 77);
  EXPECT_EQ(h.utime, 1234);
  EXPECT_EQ(h.kind, 2);
  EXPECT_EQ(h.checksum, msg.checksum);

  Canonical c;
  c.Int8(1);
  for (int32_t v : {15, 40, 6, 4, model.n_strokes}) c.Int32(v);
  c.Doubles(msg.input_mean);
  c.Doubles(msg.input_scale);
  c.Rows(msg.train_u);
  for (int32_t b : msg.block_of) c.Int32(b);
  c.Doubles(msg.block_scale);
  c.Rows(msg.block_center);
  c.Rows(msg.inducing_u);
  for (double v : msg.target_mean) c.Double(v);
  c.Rows(msg.train_y);
  c.Rows(msg.length_scale);
  for (double v : msg.signal_var) c.Double(v);
  for (double v : msg.noise_var) c.Double(v);
  c.Double(msg.jitter);
  c.Int32(3);
  c.Double(msg.phase_bias);
  c.Doubles(msg.phase_weights);
  c.Doubles(msg.var_bin_start);
  c.Rows(msg.var_scale);
  // The payload is the encoding minus the header, so the canonical form has as many bytes.
  EXPECT_EQ(c.bytes.size(), bytes.size() - kModelHeaderBytes);
  EXPECT_EQ(msg.checksum, static_cast<int64_t>(Crc32(c.bytes.data(), c.bytes.size())));

  prediction::GpTargetModel back;
  ASSERT_EQ(Refusal(bytes, &back), "");
  EXPECT_EQ(back.version, 77);
  EXPECT_EQ(back.train_u, model.train_u);
  EXPECT_EQ(back.block_of, model.block_of);
  EXPECT_EQ(back.block_center, model.block_center);
  EXPECT_EQ(back.inducing_u, model.inducing_u);
  EXPECT_EQ(back.train_y, model.train_y);
  EXPECT_EQ(back.length_scale, model.length_scale);
  EXPECT_EQ(back.input_mean, model.input_mean);
  EXPECT_EQ(back.input_scale, model.input_scale);
  EXPECT_EQ(back.block_scale, model.block_scale);
  EXPECT_EQ(back.target_mean, model.target_mean);
  EXPECT_EQ(back.signal_var, model.signal_var);
  EXPECT_EQ(back.noise_var, model.noise_var);
  EXPECT_EQ(back.jitter, model.jitter);
  EXPECT_EQ(back.n_strokes, model.n_strokes);
}

TEST(GpModelMessage, TheSizeBoundIsLcmsEncodedSize) {
  // GpModelMaxBytes uses the formula at the limits; here it is held against LCM at other sizes.
  for (int n : {1, 7, 33}) {
    test_support::RandomGpOptions o;
    o.n = n;
    o.n_inducing = 1 + n / 3;
    o.n_blocks = 1 + n / 8;
    const Msg msg = GpModelMessage(test_support::RandomGpModel(o), 1, 0);
    EXPECT_EQ(static_cast<std::size_t>(msg.getEncodedSize()), GpModelEncodedBytes(15, n, o.n_inducing, o.n_blocks));
  }
  EXPECT_GT(GpModelMaxBytes(), GpModelEncodedBytes(15, kMaxGpTrain, kMaxGpInducing, 1));
}

TEST(GpModelMessage, BadMessagesAreRefusedNamingTheField) {
  const Msg good = GpModelMessage(Model(), 5, 0);
  Msg m = good;
  m.n_inputs = 14;
  for (auto& row : m.train_u) row.pop_back();
  m.input_mean.pop_back();
  m.input_scale.pop_back();
  m.block_scale.pop_back();
  for (auto& row : m.block_center) row.pop_back();
  for (auto& row : m.inducing_u) row.pop_back();
  for (auto& row : m.length_scale) row.pop_back();
  EXPECT_EQ(Refusal(Resealed(m)), "n_inputs 14: FEATURES_STROKE has 15 inputs");

  m = good;
  m.feature_set = 3;
  EXPECT_EQ(Refusal(Resealed(m)), "feature_set 3 is neither FEATURES_STROKE (1) nor FEATURES_STROKE_SWING (2)");

  m = good;
  m.length_scale[1][3] = std::nan("");
  EXPECT_EQ(Refusal(Resealed(m)), "length_scale[1][3] is nan");

  m = good;
  m.input_scale[2] = 0.0;
  EXPECT_EQ(Refusal(Resealed(m)), "input_scale[2] is 0, must be > 0");

  m = good;
  m.train_y[0][7] = std::numeric_limits<double>::infinity();
  EXPECT_EQ(Refusal(Resealed(m)), "train_y[0][7] is inf");

  m = good;
  m.noise_var[1] = -1e-3;
  EXPECT_EQ(Refusal(Resealed(m)), "noise_var[1] is -0.001, must be > 0");

  m = good;
  m.jitter = -1.0;
  EXPECT_EQ(Refusal(Resealed(m)), "jitter is -1, must be >= 0");

  m = good;
  m.var_scale[1][2] = 0.0;
  EXPECT_EQ(Refusal(Resealed(m)), "var_scale[1][2] is 0, must be > 0");

  m = good;
  m.phase_weights[4] = std::nan("");
  EXPECT_EQ(Refusal(Resealed(m)), "phase_weights[4] is nan");

  m = good;
  m.var_bin_start[2] = m.var_bin_start[1];
  EXPECT_EQ(Refusal(Resealed(m)), "var_bin_start[2] is " + FieldNumber(m.var_bin_start[1]) +
                                      ", not above the one before: the starts must increase strictly");

  m = good;
  m.block_of[11] = 4;
  EXPECT_EQ(Refusal(Resealed(m)), "block_of[11] is 4, not a block of 0..3");

  m = good;
  for (auto& b : m.block_of)
    if (b == 2) b = 1;
  EXPECT_EQ(Refusal(Resealed(m)), "block 2 is empty: no block_of entry names it");

  // A bad checksum: the payload changed after sealing.
  m = good;
  m.train_u[0][0] += 1e-12;
  const std::string sum = Refusal(EncodeGpModel(m));
  EXPECT_EQ(sum, "checksum " + std::to_string(good.checksum) + " != payload's " + std::to_string(GpModelChecksum(m)));

  // Truncated, and trailing bytes.
  std::vector<uint8_t> bytes = EncodeGpModel(good);
  const std::size_t full = bytes.size();
  bytes.resize(full - 8);
  EXPECT_EQ(Refusal(bytes), "truncated: " + std::to_string(full - 8) +
                                " bytes, a gp_target_model_t of n_train 40, n_inducing 6, n_blocks 4 has " +
                                std::to_string(full));
  bytes.resize(20);
  EXPECT_EQ(Refusal(bytes), "truncated: 20 bytes, shorter than the header and sizes (54)");
  bytes = EncodeGpModel(good);
  bytes.push_back(0);
  EXPECT_EQ(Refusal(bytes).rfind("malformed: ", 0), 0u);

  // Another type's bytes.
  bytes = EncodeGpModel(good);
  bytes[0] ^= 1;
  EXPECT_EQ(Refusal(bytes).rfind("not a gp_target_model_t", 0), 0u);

  // A valid one is accepted.
  EXPECT_EQ(Refusal(EncodeGpModel(good)), "");
}

TEST(GpModelMessage, DeclaredSizesOutOfRangeAreRefusedBeforeAnyAllocation) {
  const std::vector<uint8_t> good = EncodeGpModel(GpModelMessage(Model(), 5, 0));
  auto with = [&](std::size_t offset, int32_t v) {
    std::vector<uint8_t> b = good;
    for (int k = 0; k < 4; ++k) b[offset + k] = static_cast<uint8_t>(static_cast<uint32_t>(v) >> (8 * (3 - k)));
    return b;
  };
  const std::size_t n_train_at = kModelHeaderBytes + 1 + 4, n_inducing_at = n_train_at + 4, n_blocks_at = n_inducing_at + 4;
  struct Case {
    std::vector<uint8_t> bytes;
    std::string reason;
  };
  const Case cases[] = {
      {with(n_train_at, 2'000'000'000), "n_train 2000000000 is out of range [1, 200000]"},
      {with(n_train_at, 0), "n_train 0 is out of range [1, 200000]"},
      {with(n_inducing_at, -3), "n_inducing -3 is out of range [1, 4096]"},
      {with(n_blocks_at, 41), "n_blocks 41 is out of range [1, n_train = 40]"},
      // In range, but more than the bytes hold: refused by size before decoding.
      {with(n_train_at, 199'999), "truncated: " + std::to_string(good.size()) +
                                      " bytes, a gp_target_model_t of n_train 199999, n_inducing 6, n_blocks 4 has at least " +
                                      std::to_string(GpModelEncodedBytes(15, 199'999, 6, 4, 0))},
      // n_var_bins sits where the arrays before it end.
      {with(good.size() - 4 - 8 * (1 + 15 + 3 + 6), 65), "n_var_bins 65 is out of range [0, 64]"},
  };
  for (const Case& c : cases) {
    prediction::GpTargetModel m;
    std::string reason;
    reason.reserve(256);
    const long before = test_support::Allocations();
    EXPECT_FALSE(DecodeGpModel(c.bytes.data(), c.bytes.size(), &m, &reason));
    EXPECT_EQ(reason, c.reason);
    // Only the reason's text (a decode would allocate a vector per declared row).
    EXPECT_LT(test_support::Allocations() - before, 50) << reason;
  }
}

TEST(GpModelMessage, AModelFileLoadsThroughTheSameChecksAndNamesItsPath) {
  const std::string path = ::testing::TempDir() + "/gp_model_message_test.gp";
  const Msg good = GpModelMessage(Model(), 9, 0);
  {
    const auto b = EncodeGpModel(good);
    std::ofstream(path, std::ios::binary).write(reinterpret_cast<const char*>(b.data()), b.size());
  }
  prediction::GpTargetModel m;
  std::string reason;
  EXPECT_TRUE(LoadGpModelFile(path, &m, &reason)) << reason;
  EXPECT_EQ(m.version, 9);
  Msg bad = good;
  bad.signal_var[0] = std::nan("");
  {
    const auto b = Resealed(bad);
    std::ofstream(path, std::ios::binary).write(reinterpret_cast<const char*>(b.data()), b.size());
  }
  EXPECT_FALSE(LoadGpModelFile(path, &m, &reason));
  EXPECT_EQ(reason, path + ": signal_var[0] is nan");
  EXPECT_FALSE(LoadGpModelFile(path + ".missing", &m, &reason));
  EXPECT_EQ(reason, path + ".missing: cannot be read");
  std::remove(path.c_str());
}

}  // namespace
}  // namespace ttbot::wire
