// TT_CONTROL's authentication in the listener (wire/command_listener.h), over an in-process LCM:
// with the default security (SHUTDOWN and RESET signed) an unsigned SHUTDOWN, a wrongly signed
// one and a replayed one are refused and counted and shut nothing down, an unsigned START still
// acts, and a SHUTDOWN signed with the key does.
#include "wire/command_listener.h"

#include <gtest/gtest.h>
#include <lcm/lcm.h>

#include <chrono>
#include <thread>
#include <vector>

#include <ttbot_msgs/control_command_t.hpp>

#include "wire/channels.h"

namespace ttbot::wire {
namespace {

std::vector<uint8_t> Encode(int8_t command) {
  ttbot_msgs::control_command_t c;
  c.utime = 1;
  c.command = command;
  std::vector<uint8_t> b(c.getEncodedSize());
  c.encode(b.data(), 0, static_cast<int>(b.size()));
  return b;
}

class Commands : public ::testing::Test {
 protected:
  Commands() {
    for (int i = 0; i < 32; ++i) (*key_)[i] = static_cast<uint8_t>(3 * i + 1);
    policy_.key = key_;
    policy_.sign_models = policy_.sign_shutdown_reset = true;
    listener_ = std::make_unique<CommandListener>(lcm_, policy_);
  }
  ~Commands() override {
    listener_.reset();
    lcm_destroy(lcm_);
  }
  // Publishes b, then an empty sentinel (refused as undecodable): the listener handles one message
  // at a time, so once the sentinel is counted b was handled to the end. Counts b's refusal.
  void Send(const std::vector<uint8_t>& b) {
    const int64_t before = listener_->stats().received(), refused = listener_->stats().refused();
    static const uint8_t kSentinel = 0;
    ASSERT_EQ(lcm_publish(lcm_, kControl, b.data(), static_cast<unsigned>(b.size())), 0);
    ASSERT_EQ(lcm_publish(lcm_, kControl, &kSentinel, 0), 0);
    const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(5);
    while (listener_->stats().received() < before + 2 && std::chrono::steady_clock::now() < deadline)
      std::this_thread::sleep_for(std::chrono::milliseconds(1));
    ASSERT_EQ(listener_->stats().received(), before + 2);
    refused_ += listener_->stats().refused() - refused - 1;
  }
  std::vector<uint8_t> Signed(int8_t command, uint64_t counter, const AuthKey& key) {
    const auto e = Encode(command);
    return SignMessage(key, kControl, counter, e.data(), e.size());
  }
  lcm_t* lcm_ = lcm_create("memq://");
  std::shared_ptr<AuthKey> key_ = std::make_shared<AuthKey>();
  AuthPolicy policy_;
  std::unique_ptr<CommandListener> listener_;
  int64_t refused_ = 0;  ///< messages sent by Send and refused (not the sentinels)
};

TEST_F(Commands, OnlyASignedShutdownShutsDown) {
  using C = ttbot_msgs::control_command_t;
  Send(Encode(C::STOP));  // unsigned: START, STOP, SERVE need no signature by default
  EXPECT_FALSE(listener_->running());
  Send(Encode(C::SHUTDOWN));
  AuthKey wrong = *key_;
  wrong[0] ^= 0x80;
  Send(Signed(C::SHUTDOWN, 2000, wrong));
  Send(Encode(C::RESET));
  EXPECT_EQ(refused_, 3);
  EXPECT_FALSE(listener_->shutdown_requested());
  EXPECT_EQ(listener_->TakeResetRequests(), 0);
  const auto start = Signed(C::START, 1000, *key_);
  Send(start);  // signed: accepted, and its counter recorded
  EXPECT_TRUE(listener_->running());
  Send(start);  // the same again: replayed
  EXPECT_EQ(refused_, 4);
  Send(Signed(C::SHUTDOWN, 999, *key_));  // signed right, counter older: replayed
  EXPECT_EQ(refused_, 5);
  EXPECT_FALSE(listener_->shutdown_requested());
  Send(Signed(C::SHUTDOWN, 1001, *key_));
  EXPECT_TRUE(listener_->shutdown_requested());
  EXPECT_EQ(refused_, 5);
}

TEST_F(Commands, SignAllCommandsRefusesAnUnsignedStop) {
  listener_.reset();
  policy_.sign_all_commands = true;
  listener_ = std::make_unique<CommandListener>(lcm_, policy_);
  Send(Encode(ttbot_msgs::control_command_t::STOP));
  EXPECT_TRUE(listener_->running());
  EXPECT_EQ(refused_, 1);
  Send(Signed(ttbot_msgs::control_command_t::STOP, 5, *key_));
  EXPECT_FALSE(listener_->running());
}

}  // namespace
}  // namespace ttbot::wire
