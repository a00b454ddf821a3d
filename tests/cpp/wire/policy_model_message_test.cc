// The reaction policy's model on the wire and on disk (wire/policy_model_message.h): a model goes
// out and comes back equal, its checksum is the CRC-32 of canonical bytes written out here field
// by field, the encoded size formula is LCM's; each kind of bad message is refused with a reason
// naming the field — a weight count that does not match the basis, a state larger than the
// decision state, an index outside it or repeated, NaN weights, a bad checksum, a truncated
// message, another type — and a message declaring a huge array is refused before anything is
// allocated for it; a model file loads through the same checks.
#include "wire/policy_model_message.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <fstream>
#include <limits>
#include <string>
#include <vector>

#include "support/allocation_counter.h"
#include "support/canonical_bytes.h"
#include "support/random_policy_model.h"
#include "wire/model_checksum.h"
#include "wire/model_header.h"

namespace ttbot::wire {
namespace {

using Msg = ttbot_msgs::policy_model_t;

decision::LspiPolicyModel Model() { return test_support::RandomPolicyModel(6, 0.05); }

std::string Refusal(const std::vector<uint8_t>& bytes, decision::LspiPolicyModel* out = nullptr) {
  decision::LspiPolicyModel m;
  std::string reason;
  const bool ok = DecodePolicyModel(bytes.data(), bytes.size(), &m, &reason);
  if (ok && out) *out = m;
  EXPECT_EQ(ok, reason.empty()) << reason;
  return reason;
}

std::vector<uint8_t> Resealed(Msg m) {
  m.checksum = PolicyModelChecksum(m);
  return EncodePolicyModel(m);
}

TEST(PolicyModelMessage, RoundTripsAndItsChecksumIsTheCanonicalBytesCrc) {
  const decision::LspiPolicyModel model = Model();
  const Msg msg = PolicyModelMessage(model, 77, 1234);
  const std::vector<uint8_t> bytes = EncodePolicyModel(msg);
  EXPECT_EQ(bytes.size(), PolicyModelEncodedBytes(7, 6));
  EXPECT_EQ(static_cast<std::size_t>(msg.getEncodedSize()), bytes.size());
  ModelHeader h;
  ASSERT_TRUE(PeekModelHeader(bytes.data(), bytes.size(), &h));
  EXPECT_EQ(h.version, 77);
  EXPECT_EQ(h.utime, 1234);
  EXPECT_EQ(h.kind, 3);

  test_support::Canonical c;
  for (int32_t v : {7, 6, 26}) c.Int32(v);
  for (int32_t v : msg.state_index) c.Int32(v);
  c.Doubles(msg.offset);
  c.Doubles(msg.scale);
  c.Rows(msg.centres);
  c.Double(msg.sigma_s);
  c.Doubles(msg.weights);
  c.Double(msg.epsilon);
  c.Int32(1000);
  EXPECT_EQ(c.bytes.size(), bytes.size() - kModelHeaderBytes);
  EXPECT_EQ(msg.checksum, static_cast<int64_t>(Crc32(c.bytes.data(), c.bytes.size())));

  decision::LspiPolicyModel back;
  ASSERT_EQ(Refusal(bytes, &back), "");
  EXPECT_EQ(back.version, 77);
  EXPECT_EQ(back.state_index, model.state_index);
  EXPECT_EQ(back.offset, model.offset);
  EXPECT_EQ(back.scale, model.scale);
  EXPECT_EQ(back.centres, model.centres);
  EXPECT_EQ(back.sigma_s, model.sigma_s);
  EXPECT_EQ(back.weights, model.weights);
  EXPECT_EQ(back.epsilon, model.epsilon);
  EXPECT_EQ(back.n_samples, model.n_samples);
}

TEST(PolicyModelMessage, TheSizeBoundIsLcmsEncodedSize) {
  for (int K : {1, 9, 300}) {
    const Msg msg = PolicyModelMessage(test_support::RandomPolicyModel(K), 1, 0);
    EXPECT_EQ(static_cast<std::size_t>(msg.getEncodedSize()), PolicyModelEncodedBytes(7, K));
  }
  EXPECT_EQ(PolicyModelMaxBytes(), PolicyModelEncodedBytes(27, kMaxPolicyCentres));
}

TEST(PolicyModelMessage, BadMessagesAreRefusedNamingTheField) {
  const Msg good = PolicyModelMessage(Model(), 5, 0);
  Msg m = good;
  m.n_weights = 25;
  m.weights.pop_back();
  EXPECT_EQ(Refusal(Resealed(m)), "n_weights 25: a basis of n_centres 6 has 4 n_centres + 2 = 26");

  m = good;  // a state with more entries than the decision state has
  m.n_state = 28;
  m.state_index.resize(28);
  m.offset.resize(28, 0.0);
  m.scale.resize(28, 1.0);
  for (auto& row : m.centres) row.resize(28, 0.0);
  EXPECT_EQ(Refusal(Resealed(m)), "n_state 28 is out of range [1, 27] (the decision state's size)");

  m = good;
  m.state_index[2] = 27;
  EXPECT_EQ(Refusal(Resealed(m)), "state_index[2] is 27, not an entry of the decision state (0..26)");

  m = good;
  m.state_index[4] = m.state_index[0];
  EXPECT_EQ(Refusal(Resealed(m)), "state_index[4] repeats entry 0");

  m = good;
  m.weights[11] = std::nan("");
  EXPECT_EQ(Refusal(Resealed(m)), "weights[11] is nan");

  m = good;
  m.centres[3][1] = -std::numeric_limits<double>::infinity();
  EXPECT_EQ(Refusal(Resealed(m)), "centres[3][1] is -inf");

  m = good;
  m.scale[6] = 0.0;
  EXPECT_EQ(Refusal(Resealed(m)), "scale[6] is 0, must be > 0");

  m = good;
  m.sigma_s = -1.0;
  EXPECT_EQ(Refusal(Resealed(m)), "sigma_s is -1, must be > 0");

  m = good;
  m.epsilon = 1.5;
  EXPECT_EQ(Refusal(Resealed(m)), "epsilon is 1.5, must be in [0, 1]");

  m = good;
  m.n_samples = -2;
  EXPECT_EQ(Refusal(Resealed(m)), "n_samples -2 is negative");

  m = good;
  m.weights[0] += 1e-12;  // after sealing
  EXPECT_EQ(Refusal(EncodePolicyModel(m)),
            "checksum " + std::to_string(good.checksum) + " != payload's " + std::to_string(PolicyModelChecksum(m)));

  std::vector<uint8_t> bytes = EncodePolicyModel(good);
  const std::size_t full = bytes.size();
  bytes.resize(full - 3);
  EXPECT_EQ(Refusal(bytes), "truncated: " + std::to_string(full - 3) +
                                " bytes, a policy_model_t of n_state 7, n_centres 6 has " + std::to_string(full));
  bytes.resize(40);
  EXPECT_EQ(Refusal(bytes), "truncated: 40 bytes, shorter than the header and sizes (45)");
  bytes = EncodePolicyModel(good);
  bytes.push_back(0);
  EXPECT_EQ(Refusal(bytes).rfind("malformed: ", 0), 0u);
  bytes = EncodePolicyModel(good);
  bytes[0] ^= 1;
  EXPECT_EQ(Refusal(bytes).rfind("not a policy_model_t (type fingerprint 0x", 0), 0u);
  m = good;
  m.kind = 2;
  EXPECT_EQ(Refusal(Resealed(m)), "kind 2 is not KIND_POLICY (3)");

  EXPECT_EQ(Refusal(EncodePolicyModel(good)), "");
}

TEST(PolicyModelMessage, DeclaredSizesOutOfRangeAreRefusedBeforeAnyAllocation) {
  const std::vector<uint8_t> good = EncodePolicyModel(PolicyModelMessage(Model(), 5, 0));
  auto with = [&](std::size_t offset, int32_t v) {
    std::vector<uint8_t> b = good;
    for (int k = 0; k < 4; ++k) b[offset + k] = static_cast<uint8_t>(static_cast<uint32_t>(v) >> (8 * (3 - k)));
    return b;
  };
  const std::size_t n_state_at = kModelHeaderBytes, n_centres_at = n_state_at + 4, n_weights_at = n_centres_at + 4;
  struct Case {
    std::vector<uint8_t> bytes;
    std::string reason;
  };
  const Case cases[] = {
      {with(n_state_at, 0), "n_state 0 is out of range [1, 27] (the decision state's size)"},
      {with(n_centres_at, 2'000'000'000), "n_centres 2000000000 is out of range [1, 4096]"},
      {with(n_weights_at, 2'000'000'000), "n_weights 2000000000: a basis of n_centres 6 has 4 n_centres + 2 = 26"},
  };
  for (const Case& c : cases) {
    decision::LspiPolicyModel m;
    std::string reason;
    reason.reserve(256);
    const long before = test_support::Allocations();
    EXPECT_FALSE(DecodePolicyModel(c.bytes.data(), c.bytes.size(), &m, &reason));
    EXPECT_EQ(reason, c.reason);
    EXPECT_LT(test_support::Allocations() - before, 50) << reason;
  }
  // In range, n_weights to match, but more than the bytes hold: refused by size before decoding.
  std::vector<uint8_t> big = with(n_centres_at, 4000);
  for (int k = 0; k < 4; ++k) big[n_weights_at + k] = static_cast<uint8_t>(uint32_t{16002} >> (8 * (3 - k)));
  decision::LspiPolicyModel m;
  std::string reason;
  reason.reserve(256);
  const long before = test_support::Allocations();
  EXPECT_FALSE(DecodePolicyModel(big.data(), big.size(), &m, &reason));
  EXPECT_EQ(reason, "truncated: " + std::to_string(good.size()) +
                        " bytes, a policy_model_t of n_state 7, n_centres 4000 has " +
                        std::to_string(PolicyModelEncodedBytes(7, 4000)));
  EXPECT_LT(test_support::Allocations() - before, 50);
}

TEST(PolicyModelMessage, AModelFileLoadsThroughTheSameChecksAndNamesItsPath) {
  const std::string path = ::testing::TempDir() + "/policy_model_message_test.policy";
  const Msg good = PolicyModelMessage(Model(), 9, 0);
  auto write = [&](const std::vector<uint8_t>& b) {
    std::ofstream(path, std::ios::binary).write(reinterpret_cast<const char*>(b.data()), b.size());
  };
  write(EncodePolicyModel(good));
  decision::LspiPolicyModel m;
  std::string reason;
  EXPECT_TRUE(LoadPolicyModelFile(path, &m, &reason)) << reason;
  EXPECT_EQ(m.version, 9);
  Msg bad = good;
  bad.weights[3] = std::nan("");
  write(Resealed(bad));
  EXPECT_FALSE(LoadPolicyModelFile(path, &m, &reason));
  EXPECT_EQ(reason, path + ": weights[3] is nan");
  EXPECT_FALSE(LoadPolicyModelFile(path + ".missing", &m, &reason));
  EXPECT_EQ(reason, path + ".missing: cannot be read");
  std::remove(path.c_str());
}

}  // namespace
}  // namespace ttbot::wire
