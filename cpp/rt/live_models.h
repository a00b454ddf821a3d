#pragma once
// The models ttbot-rt swaps in while it runs (issue 9, part 4; DESIGN.md, the learning loop):
// the registration of every kind pushed over LCM, and the loop's side of the swap.
//
//   listener thread (wire/model_listener.h)      loop, racket tick
//   ---------------------------------------      ------------------------------------------
//   message on TT_MODEL_<KIND>                   Collect the frame set in flight
//   size, header, version, decode, validate,     SwapRacketTracker, SwapTargetPredictor: a
//   build (allocates)  ──ModelSlot──────────▶      model built since? swap pointers, publish "accepted"
//   refusal ──SpscRing─────────────────────▶     PublishRefusals: "refused", with the reason
//   free the swapped-out model  ◀──────────────    (old model handed back)
//                                                 Submit the next frame set (new model)
// The loop's side allocates, frees and blocks nothing (tests/cpp/rt/realtime_safety_test.cc
// swaps a model in under the counters). A model accepted at the racket tick stamped t makes the
// frame set exposed at t: its TT_OPPONENT_RACKET (stamped t, published one racket frame later)
// carries the new model_version.
//
// The GP target predictor swaps at the same point of the racket tick (robot::ModelUpdates), before
// the tick's target prediction: every TT_TARGET_PREDICTION the accepting tick and later ones make
// carries the new model_version (with the CRF trackers the accepting tick predicts for the frame
// exposed one racket frame earlier, so that message is stamped 1/60 s before the status).
//
// The learned reaction policy swaps at the same point too (the planner's policy pointer), before
// the tick's decision step: every TT_DECISION from the accepting tick on carries its version.
//
// The striking-point database swaps there too, as the planner's selector pointer (the selector
// runs at ball ticks, on the same thread): every TT_STRIKE_PLAN from the next ball state on is
// drawn from it.
//
// Kinds registered: racket_tracker (rt/racket_tracker_kind.h), gp (rt/gp_kind.h), policy
// (rt/policy_kind.h), striking (rt/striking_kind.h). Adding one: its ModelKind in the constructor and a Swap<Kind> at the point
// of the loop where its model is idle.

#include <atomic>
#include <memory>
#include <string>
#include <vector>

#include <ttbot_msgs/loop_stats_t.hpp>
#include <ttbot_msgs/model_status_t.hpp>

#include "robot/racket_tracking.h"
#include "wire/inbound_stats.h"
#include "wire/model_listener.h"
#include "robot/robot.h"
#include "wire/publisher.h"
#include "models/camera_config.h"

namespace ttbot::rt {

class LiveModels final : public robot::ModelUpdates {
 public:
  /// Refusals published per call of PublishRefusals: a flood of bad model messages must not
  /// crowd the publisher's queue (the excess is counted and reported on stderr only).
  static constexpr int kRefusalsPerTick = 4;

  /// Subscribes to every model channel on its own LCM instance of `url` (wire/model_listener.h).
  /// `opponent_cameras`: the rig's (their image sizes); `racket`: null without racket perception;
  /// `seed`: the run's (the exploration streams of pushed policies, rt/policy_kind.h); `auth`:
  /// which pushes must be signed, and the key (wire/message_auth.h).
  LiveModels(const std::string& url, const std::vector<models::CameraConfig>& opponent_cameras,
             const robot::RacketTracking* racket, wire::Publisher* publisher, uint64_t seed,
             const wire::AuthPolicy& auth = {});

  /// The robot's racket tick (robot::ModelUpdates): PublishRefusals, SwapRacketTracker,
  /// SwapTargetPredictor, SwapPolicy, SwapSelector.
  void BetweenFrames(const robot::SwappableParts& parts, double now) override;

  /// Racket tick, between Collect and Submit: swaps in a racket tracker model built since the
  /// last call and publishes its TT_MODEL_STATUS (accepted). Realtime safe.
  void SwapRacketTracker(robot::RacketTracking* racket, int64_t utime, wire::Publisher* publisher);
  /// Racket tick, before the target prediction: swaps in a GP target predictor built since the
  /// last call (an exchange of unique_ptrs; the old predictor goes back to the listener to be
  /// freed) and publishes its TT_MODEL_STATUS (accepted). Realtime safe.
  void SwapTargetPredictor(std::unique_ptr<prediction::TargetPredictor>* predictor, int64_t utime,
                           wire::Publisher* publisher);
  /// Racket tick, before the decision step: swaps in a reaction policy built since the last call
  /// (the planner's policy pointer; the old policy goes back to the listener to be freed) and
  /// publishes its TT_MODEL_STATUS (accepted). Realtime safe.
  /// Returns whether it swapped.
  bool SwapPolicy(std::unique_ptr<decision::PreparationPolicy>* policy, int64_t utime, wire::Publisher* publisher);
  /// Policies swapped in so far (readable from any thread).
  int64_t policy_accepted() const { return policy_accepted_.load(std::memory_order_relaxed); }
  /// Policies refused so far (by the listener: decoded, not newer, invalid).
  int64_t policy_refused() const;
  /// Racket tick, or a held serve (rt/system.h): swaps in a striking-point selector built from a
  /// pushed database since the last call and publishes its TT_MODEL_STATUS. Returns whether it
  /// swapped. Realtime safe.
  bool SwapSelector(std::unique_ptr<prediction::StrikingPointSelector>* selector, int64_t utime,
                    wire::Publisher* publisher);
  /// Striking databases swapped in so far (readable from any thread).
  int64_t striking_accepted() const { return striking_accepted_.load(std::memory_order_relaxed); }
  /// Striking databases refused so far (by the listener: decoded, not newer, invalid).
  int64_t striking_refused() const;
  /// Publishes up to kRefusalsPerTick refusals on TT_MODEL_STATUS. Realtime safe.
  void PublishRefusals(int64_t utime, wire::Publisher* publisher);

  /// Sizes loop_stats_t's input fields (TT_CONTROL, then every model channel). Not in a tick.
  void SizeInputs(ttbot_msgs::loop_stats_t* msg) const;
  /// Fills them from the listeners' counters. Realtime safe.
  void FillInputs(const wire::InboundStats& control, ttbot_msgs::loop_stats_t* msg) const;

  wire::ModelListener& listener() { return *listener_; }
  const wire::ModelListener& listener() const { return *listener_; }
  /// Models swapped in so far (readable from any thread).
  int64_t accepted() const { return accepted_.load(std::memory_order_relaxed); }

 private:
  std::unique_ptr<wire::ModelListener> listener_;
  wire::Publisher* publisher_;
  void PublishAccepted(int8_t kind, int64_t version, int64_t utime, wire::Publisher* publisher);
  // Kind k's built object owning a T in `field`: exchanged with *owner, retired, announced.
  template <class Build, class T>
  bool SwapOwned(int k, int8_t kind, std::unique_ptr<T> Build::*field, std::unique_ptr<T>* owner, int64_t utime,
                 wire::Publisher* publisher);

  int racket_kind_ = -1;
  int gp_kind_ = -1;
  int policy_kind_ = -1;
  int striking_kind_ = -1;
  std::atomic<int64_t> striking_accepted_{0};
  std::atomic<int64_t> policy_accepted_{0};
  ttbot_msgs::model_status_t status_;  // reason reserved once: assigning it never allocates
  std::atomic<int64_t> accepted_{0};
};

}  // namespace ttbot::rt
