#pragma once
// Who may command the robot (issue 13, part 2): an HMAC-SHA256 over a message, carried as a
// trailer after its LCM encoding, so that the message's type, fingerprint and decoding stay those
// of its .lcm file (lcm-spy and the logs read it unchanged; LCM's decode ignores the bytes after).
//
//   signed message = encoding | "TTA1" | counter (u64, little-endian) | mac (32 bytes)
//   mac            = HMAC-SHA256(key, channel || 0x00 || counter (u64 LE) || encoding)
//
// The channel is inside the MAC, so a signed SHUTDOWN cannot be replayed on another channel, nor
// a model as another kind. The counter is the sender's wall clock at signing (ns since the
// epoch, python/ttbot/auth.py): each receiver keeps the last counter it accepted on each channel
// and refuses any counter not above it ("replayed"), and refuses counters older than its own
// start minus a slack ("stale", security.counter_slack_s), so that a message recorded before a
// restart (which forgets the counters) is replayable only within that slack. The limits: two
// senders whose clocks differ by more than the gap between their messages lose the later one
// (it is refused as replayed), and a sender whose clock is behind ttbot-rt's start by more than
// the slack is refused as stale.
//
// Verification runs on the listener threads (wire/command_listener.h, wire/model_listener.h),
// never in a tick; MACs are compared in constant time (CRYPTO_memcmp).

#include <array>
#include <cstddef>
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

namespace ttbot::wire {

/// The shared secret: 32 bytes (wire/auth_key.h reads it from security.key_file).
using AuthKey = std::array<uint8_t, 32>;

constexpr char kAuthMagic[4] = {'T', 'T', 'A', '1'};
constexpr std::size_t kAuthMacBytes = 32;
constexpr std::size_t kAuthTrailerBytes = sizeof kAuthMagic + 8 + kAuthMacBytes;  // 44

/// HMAC-SHA256 (RFC 2104 over FIPS 180-4's SHA-256) of `data` under a key of any length.
std::array<uint8_t, kAuthMacBytes> HmacSha256(const uint8_t* key, std::size_t key_size, const uint8_t* data,
                                             std::size_t size);

/// The MAC of `encoding` sent on `channel` with `counter` (the formula above).
std::array<uint8_t, kAuthMacBytes> AuthMac(const AuthKey& key, const char* channel, uint64_t counter,
                                          const uint8_t* encoding, std::size_t size);

/// `encoding` followed by its trailer (the senders' side, for tests and benchmarks; Python signs
/// on its own, python/ttbot/auth.py).
std::vector<uint8_t> SignMessage(const AuthKey& key, const char* channel, uint64_t counter, const uint8_t* encoding,
                                 std::size_t size);

/// A trailer found at the end of a message.
struct AuthTrailer {
  std::size_t payload_size = 0;  ///< the encoding's size: the bytes before the trailer
  uint64_t counter = 0;
  const uint8_t* mac = nullptr;  ///< kAuthMacBytes, inside the message
};

/// Whether the message ends with a trailer (its last 44 bytes start with the magic); fills *out.
bool ParseAuthTrailer(const uint8_t* data, std::size_t size, AuthTrailer* out);

enum class AuthVerdict {
  kSigned,        ///< trailer, MAC right, counter new: the counter is recorded
  kUnsigned,      ///< no trailer
  kBadSignature,  ///< trailer whose MAC does not match (wrong key, altered bytes, other channel)
  kReplayed,      ///< MAC right, counter not above the last accepted on this channel
  kStale,         ///< MAC right, counter older than the receiver's start minus the slack
  kNoKey,         ///< trailer, but the receiver has no key to check it
};

/// The one rule of both listeners: a trailer that fails (MAC, counter) is refused always; a
/// message not signed (no trailer, or no key to check it) is refused when it must be signed.
inline bool AuthRefuses(AuthVerdict v, bool must_sign) {
  return v == AuthVerdict::kBadSignature || v == AuthVerdict::kReplayed || v == AuthVerdict::kStale ||
         (must_sign && v != AuthVerdict::kSigned);
}

/// A refusal's reason for the verdict (stderr, TT_MODEL_STATUS).
const char* AuthVerdictText(AuthVerdict v);

/// What a receiver asks of its inbound messages (security.*, wire/security_config.h).
struct AuthPolicy {
  std::shared_ptr<const AuthKey> key;  ///< null: no key file
  uint64_t oldest_counter = 0;         ///< counters below are stale (the start minus the slack) [ns]
  bool sign_models = false;            ///< every model push must be signed
  bool sign_shutdown_reset = false;    ///< SHUTDOWN and RESET must be signed
  bool sign_all_commands = false;      ///< every TT_CONTROL command must be signed
};

/// One channel's check, on its listener thread.
class MessageVerifier {
 public:
  MessageVerifier(const char* channel, const AuthPolicy& policy)
      : channel_(channel), key_(policy.key), oldest_(policy.oldest_counter) {}

  /// Checks one message; *payload_size is the size of the encoding (without a trailer, if any,
  /// also when the verdict is a refusal).
  AuthVerdict Check(const uint8_t* data, std::size_t size, std::size_t* payload_size);
  /// The last counter accepted (0: none yet).
  uint64_t last_counter() const { return last_; }

 private:
  const char* channel_;
  std::shared_ptr<const AuthKey> key_;
  uint64_t oldest_;
  uint64_t last_ = 0;
};

}  // namespace ttbot::wire
