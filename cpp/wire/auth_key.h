#pragma once
// Reading the shared key of message authentication (wire/message_auth.h) from the file that
// security.key_file names ($TTBOT_KEY_FILE overrides it, a leading ~/ is $HOME/). Like ssh with a
// private key, a key file that its group or others may read is refused: anyone who can read it
// can command the robot.

#include <memory>
#include <string>

#include <cstdio>

#include "wire/message_auth.h"
#include "wire/security_config.h"

namespace ttbot::wire {

/// The path used: $TTBOT_KEY_FILE if set and not empty, else `configured` with ~/ expanded.
std::string ResolveKeyFile(const std::string& configured);

/// The key in `path`: 32 bytes, or 64 hex digits (what `ttbot key init` writes) and optional
/// whitespace. Null when the file does not exist (*why says so). Throws common::ConfigError naming
/// security.key_file when it exists but is readable by group or others, unreadable, or malformed.
std::shared_ptr<const AuthKey> LoadAuthKey(const std::string& path, std::string* why);

/// The listeners' policy from the config: the key loaded (throws as LoadAuthKey), counters from
/// `start_ns` (wall clock, ns since the epoch) minus the slack. When a signature is asked for and
/// there is no key, says once on `log` what will be refused and how to make a key: ttbot-rt keeps
/// running, and refuses those messages (it never falls back to accepting them unsigned).
AuthPolicy InboundAuthPolicy(const SecurityConfig& config, uint64_t start_ns, std::FILE* log = stderr);

}  // namespace ttbot::wire
