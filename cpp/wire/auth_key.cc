#include "wire/auth_key.h"

#include <sys/stat.h>

#include <cctype>
#include <cerrno>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <iterator>

#include "common/yaml_archive.h"

namespace ttbot::wire {
namespace {

[[noreturn]] void Fail(const std::string& path, const std::string& what) {
  throw common::ConfigError("security.key_file: " + path + ": " + what);
}

int HexDigit(char c) {
  if (c >= '0' && c <= '9') return c - '0';
  if (c >= 'a' && c <= 'f') return c - 'a' + 10;
  if (c >= 'A' && c <= 'F') return c - 'A' + 10;
  return -1;
}

}  // namespace

std::string ResolveKeyFile(const std::string& configured) {
  if (const char* env = std::getenv("TTBOT_KEY_FILE"); env && *env) return env;
  if (configured.rfind("~/", 0) == 0) {
    const char* home = std::getenv("HOME");
    return std::string(home ? home : "") + configured.substr(1);
  }
  return configured;
}

std::shared_ptr<const AuthKey> LoadAuthKey(const std::string& path, std::string* why) {
  struct stat st;
  if (path.empty() || ::stat(path.c_str(), &st) != 0) {
    if (!path.empty() && errno != ENOENT) Fail(path, std::strerror(errno));
    *why = "no key file " + (path.empty() ? std::string("(security.key_file is empty)") : path);
    return nullptr;
  }
  if (!S_ISREG(st.st_mode)) Fail(path, "not a regular file");
  if (st.st_mode & 077) {
    char mode[8];
    std::snprintf(mode, sizeof mode, "%04o", static_cast<unsigned>(st.st_mode & 07777));
    Fail(path, std::string("readable by group or others (mode ") + mode + "); chmod 600 " + path +
                   ", or make a new one with `ttbot key init --force`");
  }
  std::ifstream in(path, std::ios::binary);
  if (!in) Fail(path, "cannot be read");
  const std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  auto key = std::make_shared<AuthKey>();
  if (text.size() == key->size()) {
    std::memcpy(key->data(), text.data(), key->size());
    return key;
  }
  std::string hex;
  for (char c : text)
    if (!std::isspace(static_cast<unsigned char>(c))) hex += c;
  if (hex.size() != 2 * key->size())
    Fail(path, "not a key: " + std::to_string(text.size()) + " bytes, expected 32 bytes or 64 hex digits");
  for (std::size_t i = 0; i < key->size(); ++i) {
    const int hi = HexDigit(hex[2 * i]), lo = HexDigit(hex[2 * i + 1]);
    if (hi < 0 || lo < 0) Fail(path, "not a key: a character that is not a hex digit");
    (*key)[i] = static_cast<uint8_t>(hi * 16 + lo);
  }
  return key;
}

AuthPolicy InboundAuthPolicy(const SecurityConfig& config, uint64_t start_ns, std::FILE* log) {
  AuthPolicy p;
  p.sign_models = config.sign_models;
  p.sign_shutdown_reset = config.sign_shutdown_reset;
  p.sign_all_commands = config.sign_all_commands;
  const uint64_t slack_ns = static_cast<uint64_t>(config.counter_slack_s * 1e9);
  p.oldest_counter = start_ns > slack_ns ? start_ns - slack_ns : 0;
  const std::string path = ResolveKeyFile(config.key_file);
  std::string why;
  p.key = LoadAuthKey(path, &why);
  if (!p.key && (p.sign_models || p.sign_shutdown_reset || p.sign_all_commands)) {
    std::string refused = p.sign_all_commands ? "every TT_CONTROL command" : "";
    if (!p.sign_all_commands && p.sign_shutdown_reset) refused = "SHUTDOWN and RESET";
    if (p.sign_models) refused += std::string(refused.empty() ? "" : " and ") + "every model push";
    std::fprintf(log,
                 "ttbot-rt: security: %s: %s will be refused. Make a key with `ttbot key init` (or name one in "
                 "security.key_file or $TTBOT_KEY_FILE), or turn signing off (security.sign_models, "
                 "security.sign_shutdown_reset: false)\n",
                 why.c_str(), refused.c_str());
    std::fflush(log);
  }
  return p;
}

}  // namespace ttbot::wire
