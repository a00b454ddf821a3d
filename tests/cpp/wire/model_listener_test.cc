// The model listener (wire/model_listener.h) on memq:// with a racket tracker kind whose build
// is the wire decode: a newer version is built and handed over; a re-push of the same version,
// an older one, a superseded one, every kind of malformed message and 100 MB of payload are
// refused with their reasons; what the loop swapped out is freed on the listener's thread; a
// flood of refusals is counted in full while the queue to the loop stays bounded.
#include "wire/model_listener.h"

#include <gtest/gtest.h>

#include <chrono>
#include <cstring>
#include <random>
#include <thread>

#include <ttbot_msgs/ball_truth_t.hpp>
#include <ttbot_msgs/control_command_t.hpp>
#include <ttbot_msgs/model_status_t.hpp>

#include "wire/channels.h"
#include "wire/racket_tracker_model_message.h"

namespace ttbot::wire {
namespace {

std::atomic<int> g_freed{0};
std::atomic<bool> g_freed_on_caller{false};
std::thread::id g_test_thread;

struct TestModel : BuiltModel {
  perception::RacketTrackerModel model;
  ~TestModel() override {
    ++g_freed;
    if (std::this_thread::get_id() == g_test_thread) g_freed_on_caller = true;
  }
};

ModelKind TestKind() {
  ModelKind k;
  k.name = "racket_tracker";
  k.channel = kModelRacketTracker;
  k.kind = ttbot_msgs::model_status_t::KIND_RACKET_TRACKER;
  k.fingerprint = static_cast<uint64_t>(ttbot_msgs::racket_tracker_model_t::getHash());
  k.max_bytes = RacketTrackerModelMaxBytes();
  k.build = [](const uint8_t* data, std::size_t size, const ModelHeader&, std::string* reason) {
    auto m = std::make_unique<TestModel>();
    if (!DecodeRacketTrackerModel(data, size, &m->model, reason)) m.reset();
    return std::unique_ptr<BuiltModel>(std::move(m));
  };
  return k;
}

class ModelListenerTest : public ::testing::Test {
 protected:
  void SetUp() override {
    g_test_thread = std::this_thread::get_id();
    log_ = std::tmpfile();
    listener_ = std::make_unique<ModelListener>("memq://", std::vector<ModelKind>{TestKind()}, log_);
    model_ = perception::LoadRacketTrackerModel(perception::DefaultRacketTrackerModelPath());
  }
  void TearDown() override {
    listener_.reset();
    std::fclose(log_);
  }
  void Send(const std::vector<uint8_t>& bytes, const char* channel = kModelRacketTracker) {
    const int64_t before = listener_->handled(0);
    ASSERT_EQ(lcm_publish(listener_->lcm(), channel, bytes.data(), static_cast<unsigned>(bytes.size())), 0);
    WaitFor([&] { return listener_->handled(0) > before; });
  }
  template <class Msg>
  static std::vector<uint8_t> Encode(const Msg& m) {
    std::vector<uint8_t> b(m.getEncodedSize());
    m.encode(b.data(), 0, static_cast<int>(b.size()));
    return b;
  }
  std::vector<uint8_t> Model(int64_t version) { return Encode(RacketTrackerModelMessage(model_, version, 0)); }
  template <class F>
  static void WaitFor(F done, double seconds = 5.0) {
    const auto end = std::chrono::steady_clock::now() + std::chrono::duration<double>(seconds);
    bool ok = false;  // done() may have effects (Take): called until true, never after
    while (!(ok = done()) && std::chrono::steady_clock::now() < end)
      std::this_thread::sleep_for(std::chrono::milliseconds(1));
    ASSERT_TRUE(ok);
  }
  std::string LastRefusal(int64_t* version = nullptr) {
    ModelRefusal r{}, last{};
    bool any = false;
    while (listener_->PopRefusal(&r)) last = r, any = true;
    if (version) *version = last.version;
    return any ? last.reason : "<none>";
  }

  std::FILE* log_ = nullptr;
  std::unique_ptr<ModelListener> listener_;
  perception::RacketTrackerModel model_;
};

TEST_F(ModelListenerTest, ANewerVersionIsBuiltAndVersionsOnlyGoForward) {
  Send(Model(5));
  BuiltModel* m = listener_->Take(0);
  ASSERT_NE(m, nullptr);
  EXPECT_EQ(m->version, 5);
  EXPECT_EQ(static_cast<TestModel*>(m)->model.alpha, model_.alpha);
  listener_->Retire(0, m, 5);
  EXPECT_EQ(listener_->active_version(0), 5);
  EXPECT_EQ(LastRefusal(), "<none>");

  int64_t version = 0;
  Send(Model(5));  // the same again
  EXPECT_EQ(LastRefusal(&version), "version 5 is not newer than 5");
  EXPECT_EQ(version, 5);
  Send(Model(3));
  EXPECT_EQ(LastRefusal(), "version 3 is not newer than 5");
  Send(Model(0));
  EXPECT_EQ(LastRefusal(), "version 0 is not newer than 5");
  EXPECT_EQ(listener_->Take(0), nullptr);  // nothing new to swap in
  EXPECT_EQ(listener_->stats(0).received(), 4);
  EXPECT_EQ(listener_->stats(0).refused(), 3);
}

TEST_F(ModelListenerTest, AModelNotTakenYetIsSupersededByANewerOne) {
  Send(Model(2));
  Send(Model(3));
  int64_t version = 0;
  EXPECT_EQ(LastRefusal(&version), "superseded by version 3 before it was swapped in");
  EXPECT_EQ(version, 2);
  BuiltModel* m = listener_->Take(0);
  ASSERT_NE(m, nullptr);
  EXPECT_EQ(m->version, 3);
  listener_->Retire(0, m, 3);
}

TEST_F(ModelListenerTest, WhatTheLoopSwappedOutIsFreedOnTheListenerThread) {
  g_freed = 0;
  g_freed_on_caller = false;
  Send(Model(1));
  BuiltModel* m = listener_->Take(0);
  ASSERT_NE(m, nullptr);
  listener_->Retire(0, m, 1);
  WaitFor([] { return g_freed.load() == 1; });
  EXPECT_FALSE(g_freed_on_caller.load());
  // Until it is freed the slot hands out nothing; afterwards the next model.
  Send(Model(2));
  WaitFor([&] { return (m = listener_->Take(0)) != nullptr; });
  EXPECT_EQ(m->version, 2);
  listener_->Retire(0, m, 2);
}

TEST_F(ModelListenerTest, MalformedMessagesAreRefusedWithTheirReason) {
  std::mt19937 rng(7);
  std::vector<uint8_t> random(200);
  for (auto& b : random) b = static_cast<uint8_t>(rng());
  Send(random);
  EXPECT_EQ(LastRefusal().rfind("not a racket_tracker model message (type fingerprint 0x", 0), 0u);
  Send({random.begin(), random.begin() + 10});
  EXPECT_EQ(LastRefusal(), "truncated: 10 bytes, shorter than a model header");
  ttbot_msgs::control_command_t cmd{};
  cmd.command = ttbot_msgs::control_command_t::SHUTDOWN;
  Send(Encode(cmd));  // another type on the model channel, shorter than a header
  EXPECT_EQ(LastRefusal(), "truncated: 17 bytes, shorter than a model header");
  Send(Encode(ttbot_msgs::ball_truth_t{}));  // another type, long enough
  EXPECT_NE(LastRefusal().find("not a racket_tracker model message"), std::string::npos);
  const auto good = Model(9);
  Send({good.begin(), good.end() - 40});  // the right fingerprint, the body cut
  EXPECT_NE(LastRefusal().find("undecodable"), std::string::npos);
  auto other_kind = RacketTrackerModelMessage(model_, 9, 0);
  other_kind.kind = 7;
  Send(Encode(other_kind));
  EXPECT_EQ(LastRefusal(), "kind 7 on TT_MODEL_RACKET_TRACKER, which carries kind 1");
  auto bad_sum = RacketTrackerModelMessage(model_, 9, 0);
  bad_sum.checksum += 1;
  Send(Encode(bad_sum));
  EXPECT_NE(LastRefusal().find("checksum"), std::string::npos);
  EXPECT_EQ(listener_->Take(0), nullptr);
  EXPECT_EQ(listener_->stats(0).refused(), 7);
  // A refusal changes nothing: the next valid model (any newer version) is still accepted.
  Send(Model(9));
  BuiltModel* m = listener_->Take(0);
  ASSERT_NE(m, nullptr);
  listener_->Retire(0, m, 9);
}

TEST_F(ModelListenerTest, HundredMegabytesAreRefusedUnread) {
  std::vector<uint8_t> huge = Model(10);
  huge.resize(100u << 20);  // a valid model, then 100 MB of zeros
  const auto start = std::chrono::steady_clock::now();
  Send(huge);
  int64_t version = 0;
  const std::string r = LastRefusal(&version);
  const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  EXPECT_EQ(r, "too large: 104857600 bytes, a racket_tracker model has at most " +
                   std::to_string(RacketTrackerModelMaxBytes()));
  EXPECT_EQ(version, -1);
  std::printf("100 MB message refused %.0f ms after publishing (memq copies it once)\n", 1e3 * s);
  EXPECT_EQ(listener_->Take(0), nullptr);
}

TEST_F(ModelListenerTest, AFloodOfRefusalsIsCountedInFullAndQueuedBounded) {
  std::vector<uint8_t> junk(64, 0xAB);
  for (int i = 0; i < 20000; ++i)
    lcm_publish(listener_->lcm(), kModelRacketTracker, junk.data(), static_cast<unsigned>(junk.size()));
  WaitFor([&] { return listener_->handled(0) == 20000; }, 30.0);
  EXPECT_EQ(listener_->stats(0).refused(), 20000);
  int queued = 0;
  ModelRefusal r;
  while (listener_->PopRefusal(&r)) ++queued;
  EXPECT_EQ(queued, 256);
  EXPECT_EQ(listener_->refusals_dropped(), 20000 - 256);
  EXPECT_LE(listener_->stats(0).lines(), 5);  // one stderr line per second at most
}

}  // namespace
}  // namespace ttbot::wire
