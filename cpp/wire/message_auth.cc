#include "wire/message_auth.h"

#include <openssl/core_names.h>
#include <openssl/crypto.h>
#include <openssl/evp.h>
#include <openssl/params.h>

#include <cstring>
#include <stdexcept>

namespace ttbot::wire {
namespace {

// OpenSSL 3's MAC interface (HMAC_CTX is deprecated there). The MAC object is fetched once and
// shared by the listener threads (it is immutable); each message gets its own context.
EVP_MAC* HmacAlgorithm() {
  static EVP_MAC* mac = EVP_MAC_fetch(nullptr, "HMAC", nullptr);
  if (!mac) throw std::runtime_error("OpenSSL: no HMAC implementation");
  return mac;
}

class Hmac {
 public:
  Hmac(const uint8_t* key, std::size_t key_size) : ctx_(EVP_MAC_CTX_new(HmacAlgorithm())) {
    char digest[] = "SHA256";
    OSSL_PARAM params[] = {OSSL_PARAM_construct_utf8_string(OSSL_MAC_PARAM_DIGEST, digest, 0),
                           OSSL_PARAM_construct_end()};
    if (!ctx_ || !EVP_MAC_init(ctx_, key, key_size, params)) throw std::runtime_error("OpenSSL: HMAC init failed");
  }
  ~Hmac() { EVP_MAC_CTX_free(ctx_); }
  Hmac(const Hmac&) = delete;
  Hmac& operator=(const Hmac&) = delete;
  void Update(const void* data, std::size_t size) {
    if (size > 0 && !EVP_MAC_update(ctx_, static_cast<const unsigned char*>(data), size))
      throw std::runtime_error("OpenSSL: HMAC update failed");
  }
  std::array<uint8_t, kAuthMacBytes> Final() {
    std::array<uint8_t, kAuthMacBytes> out{};
    std::size_t n = 0;
    if (!EVP_MAC_final(ctx_, out.data(), &n, out.size()) || n != out.size())
      throw std::runtime_error("OpenSSL: HMAC final failed");
    return out;
  }

 private:
  EVP_MAC_CTX* ctx_;
};

void PutLe64(uint64_t v, uint8_t* out) {
  for (int i = 0; i < 8; ++i) out[i] = static_cast<uint8_t>(v >> (8 * i));
}

uint64_t GetLe64(const uint8_t* in) {
  uint64_t v = 0;
  for (int i = 7; i >= 0; --i) v = (v << 8) | in[i];
  return v;
}

}  // namespace

std::array<uint8_t, kAuthMacBytes> HmacSha256(const uint8_t* key, std::size_t key_size, const uint8_t* data,
                                             std::size_t size) {
  Hmac h(key, key_size);
  h.Update(data, size);
  return h.Final();
}

std::array<uint8_t, kAuthMacBytes> AuthMac(const AuthKey& key, const char* channel, uint64_t counter,
                                          const uint8_t* encoding, std::size_t size) {
  Hmac h(key.data(), key.size());
  h.Update(channel, std::strlen(channel) + 1);  // with its NUL: "A" + "B..." differs from "AB" + "..."
  uint8_t c[8];
  PutLe64(counter, c);
  h.Update(c, sizeof c);
  h.Update(encoding, size);
  return h.Final();
}

std::vector<uint8_t> SignMessage(const AuthKey& key, const char* channel, uint64_t counter, const uint8_t* encoding,
                                 std::size_t size) {
  std::vector<uint8_t> out(encoding, encoding + size);
  out.resize(size + kAuthTrailerBytes);
  uint8_t* t = out.data() + size;
  std::memcpy(t, kAuthMagic, sizeof kAuthMagic);
  PutLe64(counter, t + sizeof kAuthMagic);
  const auto mac = AuthMac(key, channel, counter, encoding, size);
  std::memcpy(t + sizeof kAuthMagic + 8, mac.data(), mac.size());
  return out;
}

bool ParseAuthTrailer(const uint8_t* data, std::size_t size, AuthTrailer* out) {
  if (size < kAuthTrailerBytes) return false;
  const uint8_t* t = data + size - kAuthTrailerBytes;
  if (std::memcmp(t, kAuthMagic, sizeof kAuthMagic) != 0) return false;
  out->payload_size = size - kAuthTrailerBytes;
  out->counter = GetLe64(t + sizeof kAuthMagic);
  out->mac = t + sizeof kAuthMagic + 8;
  return true;
}

const char* AuthVerdictText(AuthVerdict v) {
  switch (v) {
    case AuthVerdict::kSigned: return "signed";
    case AuthVerdict::kUnsigned: return "unsigned";
    case AuthVerdict::kBadSignature: return "bad signature";
    case AuthVerdict::kReplayed: return "replayed (counter not newer than the last accepted)";
    case AuthVerdict::kStale: return "stale (signed before ttbot-rt started, past security.counter_slack_s)";
    case AuthVerdict::kNoKey: return "no key (ttbot-rt has no security.key_file to check it; ttbot key init)";
  }
  return "?";
}

AuthVerdict MessageVerifier::Check(const uint8_t* data, std::size_t size, std::size_t* payload_size) {
  AuthTrailer t;
  if (!ParseAuthTrailer(data, size, &t)) {
    *payload_size = size;
    return AuthVerdict::kUnsigned;
  }
  *payload_size = t.payload_size;
  if (!key_) return AuthVerdict::kNoKey;
  const auto mac = AuthMac(*key_, channel_, t.counter, data, t.payload_size);
  if (CRYPTO_memcmp(mac.data(), t.mac, mac.size()) != 0) return AuthVerdict::kBadSignature;
  if (t.counter < oldest_) return AuthVerdict::kStale;
  if (t.counter <= last_) return AuthVerdict::kReplayed;
  last_ = t.counter;
  return AuthVerdict::kSigned;
}

}  // namespace ttbot::wire
