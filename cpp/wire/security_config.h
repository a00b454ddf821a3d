#pragma once
// The `security` section of the config: which inbound messages must carry an HMAC-SHA256
// (wire/message_auth.h) and where the key is. A lab that trusts its network turns signing off
// with sign_models: false and sign_shutdown_reset: false (no key file needed then); a correctly
// signed message is accepted either way.

#include <string>

#include "common/serialize.h"

namespace ttbot::wire {

struct SecurityConfig {
  /// The shared key (wire/auth_key.h; `ttbot key init` makes it); $TTBOT_KEY_FILE overrides it.
  std::string key_file = "~/.config/ttbot/key";
  bool sign_models = true;           ///< TT_MODEL_* pushes must be signed
  bool sign_shutdown_reset = true;   ///< TT_CONTROL SHUTDOWN and RESET must be signed
  bool sign_all_commands = false;    ///< START, STOP and SERVE too
  double counter_slack_s = 60.0;     ///< counters older than ttbot-rt's start minus this are stale [s]

  template <class A> void Serialize(A* a) {
    using common::Limits;
    a->Visit("key_file", &key_file,
             "file of the HMAC-SHA256 key (32 bytes, or 64 hex digits), mode 0600; ~ is $HOME; "
             "$TTBOT_KEY_FILE overrides it; `ttbot key init` makes it");
    a->Visit("sign_models", &sign_models, "refuse model pushes (TT_MODEL_*) that are not signed with the key");
    a->Visit("sign_shutdown_reset", &sign_shutdown_reset, "refuse SHUTDOWN and RESET commands that are not signed");
    a->Visit("sign_all_commands", &sign_all_commands, "refuse every TT_CONTROL command that is not signed");
    a->Visit("counter_slack_s", &counter_slack_s,
             "refuse signed messages whose counter (the sender's clock) is older than ttbot-rt's start minus this [s]",
             Limits::Range(0, 86400 * 365));
  }
};

}  // namespace ttbot::wire
