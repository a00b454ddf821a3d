// Shipped files are found beside the running code (common/shipped_file.h), not in the source
// tree: for this test executable <its folder>/config/ (the build copies the files there, as it
// does to <build>/share/ttbot and <build>/py/ttbot/config); a missing one names every place.
#include "common/shipped_file.h"

#include <gtest/gtest.h>
#include <unistd.h>

#include <climits>
#include <stdexcept>
#include <string>

#include "perception/racket_tracker_model.h"

namespace ttbot::common {
namespace {

std::string ExeDir() {
  char buf[PATH_MAX];
  const ssize_t n = readlink("/proc/self/exe", buf, sizeof buf - 1);
  EXPECT_GT(n, 0);
  std::string p(buf, n > 0 ? n : 0);
  return p.substr(0, p.rfind('/'));
}

TEST(ShippedFile, FoundBesideTheRunningCode) {
  const std::vector<std::string> c = ShippedFileCandidates("racket_tracker.yaml");
  ASSERT_GE(c.size(), 2u);
  EXPECT_EQ(c[0], ExeDir() + "/config/racket_tracker.yaml");  // a static library: its code is the executable's
  EXPECT_EQ(c[1], ExeDir() + "/../share/ttbot/racket_tracker.yaml");
  EXPECT_EQ(ShippedFilePath("racket_tracker.yaml"), c[0]);
  EXPECT_EQ(perception::DefaultRacketTrackerModelPath(), c[0]);
  const std::string source_tree = TTBOT_SOURCE_DIR;
  for (const auto& p : c) EXPECT_EQ(p.rfind(source_tree + "/config", 0), std::string::npos) << p;
}

TEST(ShippedFile, AMissingFileNamesWhereItLooked) {
  try {
    ShippedFilePath("no_such_file.yaml");
    FAIL() << "expected std::runtime_error";
  } catch (const std::runtime_error& e) {
    const std::string m = e.what();
    EXPECT_NE(m.find("shipped file no_such_file.yaml not found; looked in:"), std::string::npos) << m;
    EXPECT_NE(m.find(ExeDir() + "/config/no_such_file.yaml"), std::string::npos) << m;
    EXPECT_NE(m.find(ExeDir() + "/../share/ttbot/no_such_file.yaml"), std::string::npos) << m;
  }
}

}  // namespace
}  // namespace ttbot::common
