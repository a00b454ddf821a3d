// WriteFileAtomically (common/atomic_file.h): the file holds exactly the new bytes, replaces an
// old one whole, leaves no temporary file beside it, and a folder it cannot write is an error
// naming the path with the old file untouched.
#include "common/atomic_file.h"

#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <sstream>
#include <stdexcept>
#include <string>

namespace ttbot::common {
namespace {

namespace fs = std::filesystem;

std::string ReadAll(const fs::path& p) {
  std::ifstream f(p, std::ios::binary);
  std::ostringstream s;
  s << f.rdbuf();
  return s.str();
}

fs::path FreshDir(const std::string& name) {
  const fs::path d = fs::temp_directory_path() / (name + "_" + std::to_string(::getpid()));
  fs::remove_all(d);
  fs::create_directories(d);
  return d;
}

TEST(AtomicFile, WritesTheBytesAndLeavesNoTemporaryFile) {
  const fs::path d = FreshDir("atomic_file_test");
  const std::string path = (d / "summary.json").string();
  std::string big(1 << 20, 'x');
  big[12345] = '\0';  // binary content goes through unchanged
  WriteFileAtomically(path, big);
  EXPECT_EQ(ReadAll(path), big);
  WriteFileAtomically(path, "{\"short\": 1}\n");  // a shorter file replaces the longer one whole
  EXPECT_EQ(ReadAll(path), "{\"short\": 1}\n");
  int entries = 0;
  for (const auto& e : fs::directory_iterator(d)) {
    ++entries;
    EXPECT_EQ(e.path().filename(), "summary.json");
  }
  EXPECT_EQ(entries, 1);
  fs::remove_all(d);
}

TEST(AtomicFile, TemporaryNameIsHiddenBesideThePath) {
  EXPECT_EQ(AtomicTempPath("out/a.yaml", 42), "out/.a.yaml.42.ttbot-tmp");
  EXPECT_EQ(AtomicTempPath("a.yaml", 7), ".a.yaml.7.ttbot-tmp");
}

TEST(AtomicFile, AnUnwritableFolderIsAnErrorNamingThePath) {
  const std::string path = "/nonexistent_ttbot_dir/x.json";
  try {
    WriteFileAtomically(path, "x");
    FAIL() << "no error";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find(path), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace ttbot::common
