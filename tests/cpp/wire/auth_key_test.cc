// The key file (wire/auth_key.h): hex or raw 32 bytes are read, a file its group or others may
// read is refused naming security.key_file (like ssh), a missing file is no key (with the reason),
// and $TTBOT_KEY_FILE overrides the configured path.
#include "wire/auth_key.h"

#include <gtest/gtest.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <string>

#include "common/yaml_archive.h"

namespace ttbot::wire {
namespace {

class KeyFile : public ::testing::Test {
 protected:
  void SetUp() override {
    char tmpl[] = "/tmp/auth_key_test.XXXXXX";
    ASSERT_NE(::mkdtemp(tmpl), nullptr);
    dir_ = tmpl;
    ::unsetenv("TTBOT_KEY_FILE");
  }
  void TearDown() override { std::system(("rm -rf " + dir_).c_str()); }
  std::string Write(const std::string& name, const std::string& contents, mode_t mode) {
    const std::string path = dir_ + "/" + name;
    std::ofstream(path, std::ios::binary) << contents;
    ::chmod(path.c_str(), mode);
    return path;
  }
  std::string dir_;
};

TEST_F(KeyFile, HexAndRawKeysAreRead) {
  std::string hex;
  for (int i = 0; i < 32; ++i) {
    char b[3];
    std::snprintf(b, sizeof b, "%02x", i * 5);
    hex += b;
  }
  std::string why;
  auto k = LoadAuthKey(Write("hex", hex + "\n", 0600), &why);
  ASSERT_NE(k, nullptr);
  for (int i = 0; i < 32; ++i) EXPECT_EQ((*k)[i], i * 5);
  std::string raw(32, '\0');
  for (int i = 0; i < 32; ++i) raw[i] = static_cast<char>(255 - i);
  k = LoadAuthKey(Write("raw", raw, 0400), &why);
  ASSERT_NE(k, nullptr);
  for (int i = 0; i < 32; ++i) EXPECT_EQ((*k)[i], 255 - i);
}

TEST_F(KeyFile, AKeyOthersMayReadIsRefusedNamingTheKey) {
  const std::string path = Write("open", std::string(64, 'a'), 0640);
  std::string why;
  try {
    LoadAuthKey(path, &why);
    FAIL() << "a key readable by its group was read";
  } catch (const common::ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("security.key_file"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("0640"), std::string::npos) << e.what();
  }
  EXPECT_THROW(LoadAuthKey(Write("world", std::string(64, 'a'), 0604), &why), common::ConfigError);
}

TEST_F(KeyFile, MalformedKeysAreRefused) {
  std::string why;
  EXPECT_THROW(LoadAuthKey(Write("short", std::string(62, 'a'), 0600), &why), common::ConfigError);
  EXPECT_THROW(LoadAuthKey(Write("nothex", std::string(63, 'a') + "g", 0600), &why), common::ConfigError);
  EXPECT_THROW(LoadAuthKey(dir_, &why), common::ConfigError);  // a directory
}

TEST_F(KeyFile, AMissingFileIsNoKeyWithTheReason) {
  std::string why;
  EXPECT_EQ(LoadAuthKey(dir_ + "/none", &why), nullptr);
  EXPECT_NE(why.find(dir_ + "/none"), std::string::npos) << why;
}

TEST_F(KeyFile, TheEnvironmentOverridesTheConfigAndTildeIsHome) {
  ::setenv("HOME", "/home/someone", 1);
  EXPECT_EQ(ResolveKeyFile("~/.config/ttbot/key"), "/home/someone/.config/ttbot/key");
  EXPECT_EQ(ResolveKeyFile("/etc/ttbot/key"), "/etc/ttbot/key");
  ::setenv("TTBOT_KEY_FILE", "/run/lab.key", 1);
  EXPECT_EQ(ResolveKeyFile("/etc/ttbot/key"), "/run/lab.key");
  ::unsetenv("TTBOT_KEY_FILE");
}

TEST_F(KeyFile, WithoutAKeyThePolicySaysOnceWhatWillBeRefused) {
  ::setenv("TTBOT_KEY_FILE", (dir_ + "/none").c_str(), 1);
  std::FILE* log = std::tmpfile();
  SecurityConfig c;
  const AuthPolicy p = InboundAuthPolicy(c, /*start_ns=*/100'000'000'000ull, log);
  ::unsetenv("TTBOT_KEY_FILE");
  EXPECT_EQ(p.key, nullptr);
  EXPECT_TRUE(p.sign_models && p.sign_shutdown_reset && !p.sign_all_commands);
  EXPECT_EQ(p.oldest_counter, 40'000'000'000ull);  // 100 s less the default 60 s slack
  std::rewind(log);
  char line[512] = {};
  ASSERT_NE(std::fgets(line, sizeof line, log), nullptr);
  EXPECT_NE(std::string(line).find("SHUTDOWN and RESET and every model push will be refused"), std::string::npos)
      << line;
  EXPECT_EQ(std::fgets(line, sizeof line, log), nullptr);  // one line
  std::fclose(log);
}

}  // namespace
}  // namespace ttbot::wire
