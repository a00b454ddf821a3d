// Models swapped in while ttbot-rt runs (rt/live_models.h), in-process on memq:// and the fast
// clock, during rallies with the racket seen through rendered images and the CRF trackers:
//   - a model pushed mid-run is accepted at a racket tick and the frame set exposed at that tick
//     already uses it (its TT_OPPONENT_RACKET carries the new model_version; every earlier one
//     the start model's, 0);
//   - a re-push of the same model (newer version, same content) changes nothing but that field:
//     every other published byte (strokes, racket poses, ball truth) equals a run without it;
//   - refused models leave the one in use (its version on every pose) and are answered on
//     TT_MODEL_STATUS with their reasons;
//   - a GP target model pushed mid-run (racket pose from truth plus noise: the hook's other path)
//     makes the robot publish TT_TARGET_PREDICTION, every one with its version, each the
//     predictor's answer for the inputs it carries, which are the racket pose of its racket_utime
//     and the latest TT_BALL_STATE at or before the racket frame (extract.py's pairing); refused
//     GP models leave it in use;
//   - a reaction policy pushed mid-run decides every TT_DECISION from the accepting tick on: each
//     carries its version, and each racket-frame step's action is the greedy action of the pushed
//     Q function at the state it carries (ball-state steps wait); refused policies leave it in use.
#include "rt/live_models.h"

#include <gtest/gtest.h>
#include <lcm/eventlog.h>

#include <atomic>
#include <chrono>
#include <cmath>
#include <cstring>
#include <map>
#include <memory>
#include <string>
#include <thread>
#include <vector>

#include <ttbot_msgs/ball_state_t.hpp>
#include <ttbot_msgs/decision_t.hpp>
#include <ttbot_msgs/model_status_t.hpp>
#include <ttbot_msgs/racket_pose_t.hpp>
#include <ttbot_msgs/target_prediction_t.hpp>

#include "rt/system.h"
#include "wire/channels.h"
#include "decision/lspi_policy.h"
#include "support/random_gp_model.h"
#include "support/random_policy_model.h"
#include "wire/gp_model_message.h"
#include "wire/policy_model_message.h"
#include "wire/racket_tracker_model_message.h"

namespace ttbot::rt {
namespace {

struct Event {
  int64_t utime;
  std::string channel;
  std::vector<uint8_t> data;
};

std::vector<Event> ReadLog(const std::string& path) {
  std::vector<Event> out;
  lcm_eventlog_t* log = lcm_eventlog_create(path.c_str(), "r");
  EXPECT_NE(log, nullptr) << path;
  if (!log) return out;
  while (lcm_eventlog_event_t* e = lcm_eventlog_read_next_event(log)) {
    const auto* d = static_cast<const uint8_t*>(e->data);
    out.push_back({e->timestamp, std::string(e->channel, e->channellen), std::vector<uint8_t>(d, d + e->datalen)});
    lcm_eventlog_free_event(e);
  }
  lcm_eventlog_destroy(log);
  return out;
}

template <class Msg>
Msg Decode(const Event& e) {
  Msg m;
  EXPECT_GE(m.decode(e.data.data(), 0, static_cast<int>(e.data.size())), 0) << e.channel;
  return m;
}

std::vector<ttbot_msgs::model_status_t> Statuses(const std::vector<Event>& log) {
  std::vector<ttbot_msgs::model_status_t> out;
  for (const auto& e : log)
    if (e.channel == wire::kModelStatus) out.push_back(Decode<ttbot_msgs::model_status_t>(e));
  return out;
}

// Statuses of four pushes: the first accepted as version 5 of `kind`, the others refused with it in use.
void ExpectFirstOfFourAccepted(const std::vector<ttbot_msgs::model_status_t>& st, int8_t kind) {
  ASSERT_EQ(st.size(), 4u);
  EXPECT_TRUE(st[0].accepted) << st[0].reason;
  EXPECT_EQ(st[0].kind, int{kind});
  EXPECT_EQ(st[0].version, 5);
  for (int i = 1; i < 4; ++i) {
    EXPECT_FALSE(st[i].accepted);
    EXPECT_EQ(st[i].active_version, 5);
    std::printf("refused version %lld: %s\n", static_cast<long long>(st[i].version), st[i].reason.c_str());
  }
}

SystemConfig RallyConfig(double seconds) {
  SystemConfig c;
  c.executive.clock = ClockMode::kFast;
  c.executive.duration_s = seconds;
  c.executive.seed = 11;
  c.lcm.url = "memq://";
  c.world.opponent.enabled = true;
  c.perception.ball_source = BallSource::kProjected;  // the ball's fast vision mode; the racket from images
  // The pushes here are unsigned: signatures have their own tests (wire/message_auth_test.cc,
  // tests/python/test_auth.py); these test what a model does once it passed them.
  c.security.sign_models = c.security.sign_shutdown_reset = false;
  return c;
}

std::vector<uint8_t> ModelBytes(const perception::RacketTrackerModel& m, int64_t version) {
  const auto msg = wire::RacketTrackerModelMessage(m, version, 0);
  std::vector<uint8_t> b(msg.getEncodedSize());
  msg.encode(b.data(), 0, static_cast<int>(b.size()));
  return b;
}

// Runs the loop; `pushes` are published on the model channel while it runs, one after another
// (each once the previous one was handled, and a valid one swapped in), from when the loop has
// published `after_messages` messages (~2000 per simulated second). With duration_s 0 the run
// lasts until `then_messages` more messages have been published after the last push (so that a
// loop far ahead of its publisher on a busy machine cannot end before the pushes are swapped in).
std::vector<Event> RunLogged(const SystemConfig& config, const std::string& name,
                             std::vector<std::vector<uint8_t>> pushes, uint64_t after_messages = 3000,
                             int8_t kind = ttbot_msgs::model_status_t::KIND_RACKET_TRACKER,
                             uint64_t then_messages = 0) {
  RunOptions options;
  options.log_path = ::testing::TempDir() + "/" + name + ".lcmlog";
  auto system = std::make_unique<System>(config, options);
  std::atomic<bool> stop{false};
  auto push_all = [&] {
    if (pushes.empty()) return;
    while (system->publisher().published() < after_messages) std::this_thread::sleep_for(std::chrono::milliseconds(1));
    wire::ModelListener& listener = system->models().listener();
    const int k = listener.IndexOf(kind);
    for (const auto& p : pushes) {
      const int64_t handled = listener.handled(k), refused = listener.stats(k).refused();
      const int64_t accepted = system->models().accepted();
      lcm_publish(listener.lcm(), listener.kind(k).channel, p.data(), static_cast<unsigned>(p.size()));
      while (listener.handled(k) == handled) std::this_thread::sleep_for(std::chrono::milliseconds(1));
      if (listener.stats(k).refused() > refused) continue;
      // Built: until the loop has swapped it in (bounded: the run may end first).
      for (int i = 0; i < 3000 && system->models().accepted() == accepted; ++i)
        std::this_thread::sleep_for(std::chrono::milliseconds(1));
    }
  };
  std::thread pusher([&] {
    push_all();
    const uint64_t end = system->publisher().published() + then_messages;
    while (system->publisher().published() < end) std::this_thread::sleep_for(std::chrono::milliseconds(1));
    stop.store(true);
  });
  system->Run(config.executive.duration_s > 0 ? nullptr : &stop);
  pusher.join();
  // The log is complete once its publisher has closed it (before, its last events may still sit
  // in the writer's buffer, cut at a point that moves with every message's size).
  system.reset();
  return ReadLog(options.log_path);
}

perception::RacketTrackerModel Shipped() {
  return perception::LoadRacketTrackerModel(perception::DefaultRacketTrackerModelPath());
}

TEST(LiveModels, APushedModelIsInUseFromTheFrameSetOfTheTickThatAcceptedIt) {
  const auto log = RunLogged(RallyConfig(4.0), "accept", {ModelBytes(Shipped(), 7)}, 4000);
  std::vector<ttbot_msgs::model_status_t> statuses;
  for (const auto& e : log)
    if (e.channel == wire::kModelStatus) statuses.push_back(Decode<ttbot_msgs::model_status_t>(e));
  ASSERT_EQ(statuses.size(), 1u);
  const auto& s = statuses[0];
  EXPECT_TRUE(s.accepted) << s.reason;
  EXPECT_EQ(s.version, 7);
  EXPECT_EQ(s.active_version, 7);
  int before = 0, after = 0;
  int64_t first_new = -1;
  for (const auto& e : log) {
    if (e.channel != wire::kOpponentRacket) continue;
    const auto p = Decode<ttbot_msgs::racket_pose_t>(e);
    ASSERT_EQ(p.source, int{ttbot_msgs::racket_pose_t::SOURCE_VISION});
    if (p.utime < s.utime) {
      EXPECT_EQ(p.model_version, 0) << p.utime;
      ++before;
    } else {
      EXPECT_EQ(p.model_version, 7) << p.utime;
      if (first_new < 0) first_new = p.utime;
      ++after;
    }
  }
  std::printf("accepted at %.4f s; %d poses before (version 0), %d after (version 7), the first exposed at %.4f s\n",
              s.utime * 1e-6, before, after, first_new * 1e-6);
  EXPECT_GT(before, 10);
  EXPECT_GT(after, 60);
  // The frame set exposed at the accepting tick is the first with the new model: latency 0 frames
  // of exposure, published one racket frame (1/60 s) later.
  EXPECT_EQ(first_new, s.utime);
}

TEST(LiveModels, ARePushOfTheSameModelChangesNothingButTheVersionField) {
  // 7 s: two balls towards the robot judged (a rally's feed is not one).
  const SystemConfig config = RallyConfig(7.0);
  const auto plain = RunLogged(config, "plain", {});
  const auto pushed = RunLogged(config, "pushed", {ModelBytes(Shipped(), 1)});
  // The same events in the same order, apart from the status message itself.
  std::vector<const Event*> a, b;
  for (const auto& e : plain) a.push_back(&e);
  int64_t accepted_at = -1;
  for (const auto& e : pushed) {
    if (e.channel == wire::kModelStatus) {
      const auto s = Decode<ttbot_msgs::model_status_t>(e);
      EXPECT_TRUE(s.accepted) << s.reason;
      accepted_at = s.utime;
      continue;
    }
    b.push_back(&e);
  }
  ASSERT_GT(accepted_at, 0);
  ASSERT_EQ(a.size(), b.size());
  std::map<std::string, int> compared;
  int strokes = 0, repushed_poses = 0;
  for (size_t i = 0; i < a.size(); ++i) {
    ASSERT_EQ(a[i]->channel, b[i]->channel) << i;
    ASSERT_EQ(a[i]->utime, b[i]->utime) << i;
    const std::string& ch = a[i]->channel;
    if (ch == wire::kLoopStats) continue;  // wall-clock measurements
    if (ch == wire::kOpponentRacket) {
      auto pa = Decode<ttbot_msgs::racket_pose_t>(*a[i]), pb = Decode<ttbot_msgs::racket_pose_t>(*b[i]);
      EXPECT_EQ(pb.model_version, pb.utime >= accepted_at ? 1 : 0);
      repushed_poses += pb.model_version == 1;
      pb.model_version = pa.model_version;
      std::vector<uint8_t> ea(pa.getEncodedSize()), eb(pb.getEncodedSize());
      pa.encode(ea.data(), 0, static_cast<int>(ea.size()));
      pb.encode(eb.data(), 0, static_cast<int>(eb.size()));
      EXPECT_EQ(ea, eb) << "racket pose at " << pa.utime;
    } else {
      EXPECT_EQ(a[i]->data, b[i]->data) << ch << " at " << a[i]->utime;
    }
    strokes += ch == wire::kStrokeResult;
    ++compared[ch];
  }
  std::printf("%zu events compared, %d stroke results, %d racket poses after the re-push at %.3f s\n", a.size(),
              strokes, repushed_poses, accepted_at * 1e-6);
  EXPECT_GE(strokes, 2);
  EXPECT_GT(repushed_poses, 60);
}

TEST(LiveModels, RefusedModelsLeaveTheModelInUse) {
  auto nan_msg = wire::RacketTrackerModelMessage(Shipped(), 9, 0);
  nan_msg.alpha[0] = std::nan("");
  nan_msg.checksum = wire::RacketTrackerModelChecksum(nan_msg);
  std::vector<uint8_t> nan_bytes(nan_msg.getEncodedSize());
  nan_msg.encode(nan_bytes.data(), 0, static_cast<int>(nan_bytes.size()));
  auto bad_sum = ModelBytes(Shipped(), 10);
  bad_sum[30] ^= 1;  // a bit of the checksum field
  const auto log = RunLogged(RallyConfig(3.0), "refused",
                       {ModelBytes(Shipped(), 5), nan_bytes, bad_sum, ModelBytes(Shipped(), 4)});
  std::vector<ttbot_msgs::model_status_t> st;
  for (const auto& e : log)
    if (e.channel == wire::kModelStatus) st.push_back(Decode<ttbot_msgs::model_status_t>(e));
  ASSERT_EQ(st.size(), 4u);
  EXPECT_TRUE(st[0].accepted);
  for (int i = 1; i < 4; ++i) {
    EXPECT_FALSE(st[i].accepted);
    EXPECT_EQ(st[i].active_version, 5);
    std::printf("refused version %lld: %s\n", static_cast<long long>(st[i].version), st[i].reason.c_str());
  }
  EXPECT_EQ(st[1].reason, "invalid model: alpha[0]: nan is not finite");
  EXPECT_NE(st[2].reason.find("checksum"), std::string::npos);
  EXPECT_EQ(st[3].reason, "version 4 is not newer than 5");
  int last_version = -2;
  for (const auto& e : log)
    if (e.channel == wire::kOpponentRacket) last_version = Decode<ttbot_msgs::racket_pose_t>(e).model_version;
  EXPECT_EQ(last_version, 5);
}

TEST(LiveModels, APushedGpModelPredictsAtEveryRacketFrameAndRefusedOnesLeaveItInUse) {
  SystemConfig config = RallyConfig(0.0);  // until 8000 messages (~4 s) after the last push
  config.perception.racket.source = RacketSource::kTruthPlusNoise;
  test_support::RandomGpOptions o;
  o.n = 300;
  o.n_inducing = 30;
  o.n_blocks = 6;
  const prediction::GpTargetModel model = test_support::RandomGpModel(o);
  const auto good = wire::GpModelMessage(model, 5, 0);
  auto nan_msg = wire::GpModelMessage(model, 9, 0);
  nan_msg.length_scale[1][3] = std::nan("");
  nan_msg.checksum = wire::GpModelChecksum(nan_msg);
  auto bad_sum = wire::EncodeGpModel(wire::GpModelMessage(model, 10, 0));
  bad_sum[30] ^= 1;  // a bit of the checksum field
  const auto log = RunLogged(config, "gp",
                             {wire::EncodeGpModel(good), wire::EncodeGpModel(nan_msg), bad_sum,
                              wire::EncodeGpModel(wire::GpModelMessage(model, 4, 0))},
                             3000, ttbot_msgs::model_status_t::KIND_GP, 8000);
  const auto st = Statuses(log);
  ASSERT_NO_FATAL_FAILURE(ExpectFirstOfFourAccepted(st, ttbot_msgs::model_status_t::KIND_GP));
  EXPECT_EQ(st[1].reason, "length_scale[1][3] is nan");
  EXPECT_EQ(st[2].reason.rfind("checksum ", 0), 0u) << st[2].reason;
  EXPECT_EQ(st[3].reason, "version 4 is not newer than 5");

  // Every prediction: the pushed model's, for the inputs it carries, paired as the data sets pair them.
  prediction::GpTargetPredictor reference(model);
  std::vector<ttbot_msgs::ball_state_t> balls;
  std::map<int64_t, ttbot_msgs::racket_pose_t> rackets;
  int valid = 0, total = 0;
  int64_t first = -1;
  for (const auto& e : log) {
    if (e.channel == wire::kBallState) balls.push_back(Decode<ttbot_msgs::ball_state_t>(e));
    if (e.channel == wire::kOpponentRacket) {
      const auto r = Decode<ttbot_msgs::racket_pose_t>(e);
      rackets[r.utime] = r;
    }
    if (e.channel != wire::kTargetPrediction) continue;
    const auto p = Decode<ttbot_msgs::target_prediction_t>(e);
    ++total;
    if (first < 0) first = p.utime;
    EXPECT_EQ(p.model_version, 5);
    EXPECT_GT(p.flight_id, 0);
    if (!p.valid) {
      EXPECT_EQ(p.n_inputs, 0);
      continue;
    }
    ++valid;
    ASSERT_EQ(p.n_inputs, 15);
    ASSERT_EQ(p.racket_utime, p.utime);
    ASSERT_TRUE(rackets.count(p.racket_utime)) << p.racket_utime;
    const auto& r = rackets[p.racket_utime];
    for (int i = 0; i < 3; ++i) {
      EXPECT_EQ(p.inputs[i], r.center[i]);
      EXPECT_EQ(p.inputs[3 + i], r.velocity[i]);
      EXPECT_EQ(p.inputs[6 + i], r.normal[i]);
    }
    // The latest ball state published with utime <= the racket frame's (all published so far:
    // the log is in publication order and a prediction comes after the states it may use).
    const ttbot_msgs::ball_state_t* latest = nullptr;
    for (const auto& b : balls)
      if (b.utime <= p.utime && (!latest || b.utime >= latest->utime)) latest = &b;
    ASSERT_NE(latest, nullptr);
    EXPECT_EQ(p.ball_utime, latest->utime);
    for (int i = 0; i < 3; ++i) {
      EXPECT_EQ(p.inputs[9 + i], latest->pos[i]);
      EXPECT_EQ(p.inputs[12 + i], latest->vel[i]);
    }
    double mean[2], var[2];
    reference.PredictInputs(p.inputs.data(), mean, var);
    EXPECT_EQ(p.mean_x, mean[0]);
    EXPECT_EQ(p.mean_z, mean[1]);
    EXPECT_EQ(p.var_x, var[0]);
    EXPECT_EQ(p.var_z, var[1]);
    EXPECT_GE(p.time_since_swing, 0.0);
  }
  std::printf("GP accepted at %.3f s; %d target predictions (%d valid), the first at %.3f s\n", st[0].utime * 1e-6,
              total, valid, first * 1e-6);
  EXPECT_GE(first, st[0].utime - 20000);  // none before the model (NoTargetPredictor publishes nothing)
  EXPECT_GT(valid, 30);
}

TEST(LiveModels, APushedPolicyDecidesFromTheAcceptingTickOnAndRefusedOnesLeaveItInUse) {
  SystemConfig config = RallyConfig(0.0);  // until 8000 messages (~4 s) after the last push
  config.perception.racket.source = RacketSource::kTruthPlusNoise;
  const decision::LspiPolicyModel model = test_support::TimedPolicyModel();
  const auto good = wire::PolicyModelMessage(model, 5, 0);
  auto nan_msg = wire::PolicyModelMessage(model, 9, 0);
  nan_msg.weights[4] = std::nan("");
  nan_msg.checksum = wire::PolicyModelChecksum(nan_msg);
  auto short_basis = wire::PolicyModelMessage(model, 10, 0);
  short_basis.n_weights -= 1;
  short_basis.weights.pop_back();
  short_basis.checksum = wire::PolicyModelChecksum(short_basis);
  const auto log = RunLogged(config, "policy",
                             {wire::EncodePolicyModel(good), wire::EncodePolicyModel(nan_msg),
                              wire::EncodePolicyModel(short_basis),
                              wire::EncodePolicyModel(wire::PolicyModelMessage(model, 4, 0))},
                             3000, ttbot_msgs::model_status_t::KIND_POLICY, 8000);
  const auto st = Statuses(log);
  ASSERT_NO_FATAL_FAILURE(ExpectFirstOfFourAccepted(st, ttbot_msgs::model_status_t::KIND_POLICY));
  EXPECT_EQ(st[1].reason, "weights[4] is nan");
  EXPECT_EQ(st[2].reason, "n_weights 61: a basis of n_centres 15 has 4 n_centres + 2 = 62");
  EXPECT_EQ(st[3].reason, "version 4 is not newer than 5");

  decision::LspiPolicy reference(model, 0);
  int racket_steps = 0, moves = 0, before = 0;
  for (const auto& e : log) {
    if (e.channel != wire::kDecision) continue;
    const auto d = Decode<ttbot_msgs::decision_t>(e);
    if (d.utime < st[0].utime) {
      EXPECT_EQ(d.policy_version, 0);
      ++before;
      continue;
    }
    if (d.utime == st[0].utime) continue;  // the accepting tick: a ball-state step may come first
    EXPECT_EQ(d.policy_version, 5);
    EXPECT_FALSE(d.explore);
    ASSERT_EQ(d.n_state, decision::kDecisionStateSize);
    if (d.step_source == ttbot_msgs::decision_t::SOURCE_BALL_STATE) {
      EXPECT_EQ(d.action, 0);
      continue;
    }
    ++racket_steps;
    double q[decision::kNumActions];
    reference.QValues(d.state.data(), q);
    EXPECT_EQ(d.action, decision::LspiPolicy::Greedy(q)) << "at " << d.utime;
    moves += d.action != 0;
  }
  std::printf("policy accepted at %.3f s; %d decisions before, %d racket-frame steps after (%d moves)\n",
              st[0].utime * 1e-6, before, racket_steps, moves);
  EXPECT_GT(before, 0);
  EXPECT_GT(racket_steps, 2 * moves);  // waits before each move
  EXPECT_GT(moves, 0);
}

}  // namespace
}  // namespace ttbot::rt
