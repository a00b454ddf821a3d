// AsyncStage: one job in flight, its output visible after Collect, no allocation in the hand-off.
#include "common/async_stage.h"

#include <gtest/gtest.h>

#include <chrono>
#include <thread>

#include "support/allocation_counter.h"

namespace ttbot::common {
namespace {

TEST(AsyncStage, RunsEachSubmittedJobOnceAndHandsItsOutputBack) {
  int input = 0, output = 0, runs = 0;
  AsyncStage stage("square", [&] {
    output = input * input;
    ++runs;
  });
  EXPECT_FALSE(stage.Collect(true));  // nothing submitted
  const long before = test_support::Allocations();
  long sum = 0;
  for (int k = 1; k <= 500; ++k) {
    input = k;
    ASSERT_TRUE(stage.Submit());
    EXPECT_FALSE(stage.Submit());  // one job in flight
    ASSERT_TRUE(stage.Collect(/*wait=*/true));
    EXPECT_EQ(output, k * k);
    sum += output;
  }
  EXPECT_EQ(test_support::Allocations() - before, 0);
  EXPECT_EQ(runs, 500);
  EXPECT_EQ(sum, 500L * 501 * 1001 / 6);
  EXPECT_EQ(stage.late(), 0);
}

TEST(AsyncStage, AnUnfinishedJobIsLateAndCollectedAtTheNextTry) {
  std::atomic<bool> release{false};
  int output = 0;
  AsyncStage stage("slow", [&] {
    while (!release.load()) std::this_thread::sleep_for(std::chrono::microseconds(50));
    output = 7;
  });
  ASSERT_TRUE(stage.Submit());
  EXPECT_FALSE(stage.Collect(/*wait=*/false));
  EXPECT_EQ(stage.late(), 1);
  EXPECT_EQ(stage.waited(), 0);  // Collect(false) never waits
  EXPECT_TRUE(stage.in_flight());
  release = true;
  EXPECT_TRUE(stage.Collect(/*wait=*/true));
  EXPECT_EQ(output, 7);
  EXPECT_FALSE(stage.in_flight());
}

}  // namespace
}  // namespace ttbot::common
