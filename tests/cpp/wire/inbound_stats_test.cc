// Refusals on a subscribed channel (wire/inbound_stats.h): every one is counted, but stderr gets
// at most one line per interval, naming how many went unreported; the end of a flood is
// reported once the interval has passed.
#include "wire/inbound_stats.h"

#include <gtest/gtest.h>

#include <chrono>
#include <cstdio>
#include <string>
#include <thread>

namespace ttbot::wire {
namespace {

std::string Contents(std::FILE* f) {
  std::fflush(f);
  std::rewind(f);
  std::string s;
  char buf[4096];
  for (size_t n; (n = std::fread(buf, 1, sizeof buf, f)) > 0;) s.append(buf, n);
  return s;
}

int Lines(const std::string& s) {
  int n = 0;
  for (char c : s) n += c == '\n';
  return n;
}

TEST(InboundStats, AFloodIsCountedInFullAndReportedOncePerInterval) {
  std::FILE* f = std::tmpfile();
  ASSERT_NE(f, nullptr);
  InboundStats stats("TT_TEST", /*interval_ns=*/200'000'000, f);
  const auto start = std::chrono::steady_clock::now();
  for (int i = 0; i < 100000; ++i) {
    stats.Received();
    stats.Refused("unknown command " + std::to_string(i % 100 + 5));
  }
  const double took_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  EXPECT_EQ(stats.received(), 100000);
  EXPECT_EQ(stats.refused(), 100000);
  // One line per started 0.2 s interval of the flood (it takes well under a second).
  EXPECT_LE(stats.lines(), 1 + static_cast<int>(took_s / 0.2) + 1);
  std::string text = Contents(f);
  EXPECT_EQ(Lines(text), stats.lines());
  EXPECT_EQ(text.rfind("ttbot-rt: TT_TEST: refused: unknown command 5\n", 0), 0u) << text;
  // The flood's end: the suppressed count is written once the interval has passed, then nothing.
  stats.ReportSuppressed();  // too early (unless the flood itself took > 0.2 s)
  std::this_thread::sleep_for(std::chrono::milliseconds(250));
  stats.ReportSuppressed();
  stats.ReportSuppressed();
  text = Contents(f);
  EXPECT_NE(text.find("more messages since the last report"), std::string::npos) << text;
  EXPECT_LE(Lines(text), 3 + static_cast<int>(took_s / 0.2) + 1);
  std::fclose(f);
}

TEST(InboundStats, RefusalsFarApartAreEachReported) {
  std::FILE* f = std::tmpfile();
  InboundStats stats("TT_TEST", /*interval_ns=*/1'000'000, f);
  for (int i = 0; i < 3; ++i) {
    stats.Refused("bad " + std::to_string(i));
    std::this_thread::sleep_for(std::chrono::milliseconds(3));
  }
  EXPECT_EQ(stats.lines(), 3);
  EXPECT_NE(Contents(f).find("refused: bad 2\n"), std::string::npos);
  std::fclose(f);
}

}  // namespace
}  // namespace ttbot::wire
