// Message authentication (wire/message_auth.h): HMAC-SHA256 against RFC 4231's test vectors, and
// the trailer and counter rules a receiver applies — every way a message can fail is refused with
// its own verdict, and only a message signed with the key, on its channel, with a new counter, passes.
#include "wire/message_auth.h"

#include <gtest/gtest.h>

#include <string>
#include <vector>

namespace ttbot::wire {
namespace {

std::string Hex(const std::array<uint8_t, kAuthMacBytes>& mac) {
  static const char* d = "0123456789abcdef";
  std::string s;
  for (uint8_t b : mac) s += {d[b >> 4], d[b & 15]};
  return s;
}

std::string Mac(const std::vector<uint8_t>& key, const std::string& data) {
  return Hex(HmacSha256(key.data(), key.size(), reinterpret_cast<const uint8_t*>(data.data()), data.size()));
}

TEST(HmacSha256, MatchesRfc4231TestVectors) {
  // RFC 4231 section 4: cases 1, 2, 3, 6 and 7 (case 5 truncates the output; 4 is like 3).
  EXPECT_EQ(Mac(std::vector<uint8_t>(20, 0x0b), "Hi There"),
            "b0344c61d8db38535ca8afceaf0bf12b881dc200c9833da726e9376c2e32cff7");
  EXPECT_EQ(Mac({'J', 'e', 'f', 'e'}, "what do ya want for nothing?"),
            "5bdcc146bf60754e6a042426089575c75a003f089d2739839dec58b964ec3843");
  EXPECT_EQ(Mac(std::vector<uint8_t>(20, 0xaa), std::string(50, '\xdd')),
            "773ea91e36800e46854db8ebd09181a72959098b3ef8c122d9635514ced565fe");
  // Keys longer than SHA-256's 64-byte block are hashed first.
  EXPECT_EQ(Mac(std::vector<uint8_t>(131, 0xaa), "Test Using Larger Than Block-Size Key - Hash Key First"),
            "60e431591ee0b67f0d8a26aacbf5b77f8e0bc6213728c5140546040f0ee37f54");
  EXPECT_EQ(Mac(std::vector<uint8_t>(131, 0xaa),
                "This is a test using a larger than block-size key and a larger than block-size data. The key needs "
                "to be hashed before being used by the HMAC algorithm."),
            "9b09ffa71b942fcb27635fbcd5b0e944bfdc63644f0713938a7f51535c3a35e2");
}

TEST(AuthMac, IsTheHmacOfChannelNulCounterAndEncoding) {
  AuthKey key;
  for (int i = 0; i < 32; ++i) key[i] = static_cast<uint8_t>(i * 7 + 1);
  const std::vector<uint8_t> enc = {1, 2, 3, 250};
  const uint64_t counter = 0x0102030405060708ull;
  std::vector<uint8_t> data = {'T', 'T', '_', 'C', 'O', 'N', 'T', 'R', 'O', 'L', 0, 8, 7, 6, 5, 4, 3, 2, 1};
  data.insert(data.end(), enc.begin(), enc.end());
  EXPECT_EQ(Hex(AuthMac(key, "TT_CONTROL", counter, enc.data(), enc.size())),
            Hex(HmacSha256(key.data(), key.size(), data.data(), data.size())));
}

class Verifier : public ::testing::Test {
 protected:
  Verifier() {
    for (int i = 0; i < 32; ++i) (*key_)[i] = static_cast<uint8_t>(0x5a ^ i);
    policy_.key = key_;
    policy_.oldest_counter = 1000;
  }
  std::vector<uint8_t> Signed(uint64_t counter, const char* channel = "TT_CONTROL") const {
    return SignMessage(*key_, channel, counter, payload_.data(), payload_.size());
  }
  AuthVerdict Check(MessageVerifier* v, const std::vector<uint8_t>& m, std::size_t* size = nullptr) {
    std::size_t n = 0;
    const AuthVerdict r = v->Check(m.data(), m.size(), &n);
    if (size) *size = n;
    return r;
  }
  std::shared_ptr<AuthKey> key_ = std::make_shared<AuthKey>();
  AuthPolicy policy_;
  std::vector<uint8_t> payload_ = {0x11, 0x22, 0x33, 0x44, 0x55, 0x66, 0x77, 0x88, 0x99, 0x05};
};

TEST_F(Verifier, ASignedMessagePassesOnceAndGivesItsEncodingsSize) {
  MessageVerifier v("TT_CONTROL", policy_);
  const auto m = Signed(5000);
  ASSERT_EQ(m.size(), payload_.size() + kAuthTrailerBytes);
  std::size_t n = 0;
  EXPECT_EQ(Check(&v, m, &n), AuthVerdict::kSigned);
  EXPECT_EQ(n, payload_.size());
  EXPECT_EQ(v.last_counter(), 5000u);
  EXPECT_EQ(Check(&v, m), AuthVerdict::kReplayed);           // the same bytes again
  EXPECT_EQ(Check(&v, Signed(4999)), AuthVerdict::kReplayed);  // an older counter, signed right
  EXPECT_EQ(Check(&v, Signed(5001)), AuthVerdict::kSigned);
  EXPECT_EQ(v.last_counter(), 5001u);
}

TEST_F(Verifier, EveryAlterationIsABadSignatureAndDoesNotMoveTheCounter) {
  MessageVerifier v("TT_CONTROL", policy_);
  const auto good = Signed(7000);
  for (std::size_t byte = 0; byte < good.size(); ++byte) {
    if (byte >= payload_.size() && byte < payload_.size() + sizeof kAuthMagic) continue;  // the magic: unsigned
    for (int bit = 0; bit < 8; ++bit) {
      auto m = good;
      m[byte] ^= static_cast<uint8_t>(1 << bit);
      ASSERT_EQ(Check(&v, m), AuthVerdict::kBadSignature) << "byte " << byte << " bit " << bit;
    }
  }
  AuthKey other = *key_;
  other[31] ^= 1;
  EXPECT_EQ(Check(&v, SignMessage(other, "TT_CONTROL", 7000, payload_.data(), payload_.size())),
            AuthVerdict::kBadSignature);                                          // wrong key
  EXPECT_EQ(Check(&v, Signed(7000, "TT_CONTROM")), AuthVerdict::kBadSignature);  // another channel
  EXPECT_EQ(Check(&v, Signed(7000, "TT_CONTROL_")), AuthVerdict::kBadSignature);
  EXPECT_EQ(v.last_counter(), 0u);
  EXPECT_EQ(Check(&v, good), AuthVerdict::kSigned);  // nothing above moved the counter
}

TEST_F(Verifier, NoTrailerIsUnsignedAndATruncatedOneIsNotATrailer) {
  MessageVerifier v("TT_CONTROL", policy_);
  std::size_t n = 0;
  EXPECT_EQ(Check(&v, payload_, &n), AuthVerdict::kUnsigned);
  EXPECT_EQ(n, payload_.size());
  const auto m = Signed(9000);
  for (std::size_t cut = 1; cut <= kAuthTrailerBytes; ++cut) {
    std::vector<uint8_t> t(m.begin(), m.end() - cut);  // the magic no longer 44 bytes from the end
    const AuthVerdict r = Check(&v, t, &n);
    EXPECT_TRUE(r == AuthVerdict::kUnsigned || r == AuthVerdict::kBadSignature) << cut;
    EXPECT_NE(r, AuthVerdict::kSigned);
  }
  EXPECT_EQ(Check(&v, std::vector<uint8_t>(m.end() - kAuthTrailerBytes, m.end()), &n), AuthVerdict::kBadSignature);
  EXPECT_EQ(n, 0u);  // a bare trailer: an empty encoding, signed by someone else
  AuthTrailer t;
  EXPECT_FALSE(ParseAuthTrailer(m.data(), kAuthTrailerBytes - 1, &t));
  ASSERT_TRUE(ParseAuthTrailer(m.data(), m.size(), &t));
  EXPECT_EQ(t.counter, 9000u);
  EXPECT_EQ(t.payload_size, payload_.size());
}

TEST_F(Verifier, CountersBeforeTheStartMinusTheSlackAreStale) {
  MessageVerifier v("TT_CONTROL", policy_);
  EXPECT_EQ(Check(&v, Signed(999)), AuthVerdict::kStale);
  EXPECT_EQ(Check(&v, Signed(1000)), AuthVerdict::kSigned);
}

TEST_F(Verifier, WithoutAKeyATrailerCannotBeChecked) {
  policy_.key = nullptr;
  MessageVerifier v("TT_CONTROL", policy_);
  std::size_t n = 0;
  EXPECT_EQ(Check(&v, Signed(5000), &n), AuthVerdict::kNoKey);
  EXPECT_EQ(n, payload_.size());
}

TEST(AuthRefuses, FailedTrailersAlwaysUnsignedOnlyWhereASignatureIsAskedFor) {
  for (bool must : {false, true}) {
    EXPECT_FALSE(AuthRefuses(AuthVerdict::kSigned, must));
    EXPECT_TRUE(AuthRefuses(AuthVerdict::kBadSignature, must));
    EXPECT_TRUE(AuthRefuses(AuthVerdict::kReplayed, must));
    EXPECT_TRUE(AuthRefuses(AuthVerdict::kStale, must));
    EXPECT_EQ(AuthRefuses(AuthVerdict::kUnsigned, must), must);
    EXPECT_EQ(AuthRefuses(AuthVerdict::kNoKey, must), must);
  }
}

}  // namespace
}  // namespace ttbot::wire
