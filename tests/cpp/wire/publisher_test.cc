// wire::Publisher's DiscardAll form (the outcome episodes' runs, which nobody listens to): it
// takes every message, sends and queues none, and needs no LCM.
#include <gtest/gtest.h>

#include <lcm/lcm.h>

#include <atomic>

#include <ttbot_msgs/ball_truth_t.hpp>

#include "wire/publisher.h"

namespace ttbot::wire {
namespace {

void Count(const lcm_recv_buf_t*, const char*, void* user) { ++*static_cast<int*>(user); }

TEST(Publisher, DiscardAllTakesEveryMessageAndSendsNone) {
  Publisher p(Publisher::DiscardAll{});
  EXPECT_TRUE(p.discards());
  EXPECT_EQ(p.lcm(), nullptr);
  ttbot_msgs::ball_truth_t m{};
  for (int i = 0; i < 10000; ++i) EXPECT_TRUE(p.Publish("TT_BALL_TRUTH", m));  // more than any ring holds
  EXPECT_EQ(p.discarded(), 10000u);
  EXPECT_EQ(p.published(), 0u);
  EXPECT_EQ(p.dropped(), 0u);
  EXPECT_EQ(p.pending(), 0u);
  p.Flush();  // returns: nothing is pending
}

TEST(Publisher, AnOrdinaryPublisherStillDeliversOnMemq) {
  Publisher p("memq://", "", 16);
  int received = 0;
  lcm_subscribe(p.lcm(), "TT_BALL_TRUTH", &Count, &received);
  ttbot_msgs::ball_truth_t m{};
  ASSERT_TRUE(p.Publish("TT_BALL_TRUTH", m));
  p.Flush();
  while (lcm_handle_timeout(p.lcm(), 100) > 0) {
  }
  EXPECT_FALSE(p.discards());
  EXPECT_EQ(p.discarded(), 0u);
  EXPECT_EQ(p.published(), 1u);
  EXPECT_EQ(received, 1);
}

}  // namespace
}  // namespace ttbot::wire
