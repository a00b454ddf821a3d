#pragma once
// Models pushed to ttbot-rt over LCM (the learning loop of DESIGN.md): subscribes to every
// registered kind's channel on its own LCM instance and thread, and turns each message into a
// model built and ready to swap in, or a refusal — never on the realtime thread.
//
// For each message on kind k's channel, in this order (the first failing check is the reason):
//   size       the encoding (without a signature trailer) at most k.max_bytes (so a huge message
//              is refused before anything is decoded or hashed)
//   signature  the trailer of wire/message_auth.h: a trailer whose MAC, counter or key fails is
//              refused, and so is a message without one when the policy's sign_models asks for it
//              (the version in the refusal is the header's, unauthenticated, so that the pusher
//              gets its answer); the kind's checks below see the encoding without the trailer
//   header     the common model header (model_header.h): k's fingerprint, k's kind value
//   version    strictly newer than every version of k that passed validation before (in use or
//              pending): a re-push of the same version is refused as "not newer"
//   build      k.build: the kind's decode, validation (declared sizes, checksum, finite
//              numbers, ranges) and construction of the object the loop swaps in
// A built model goes into k's ModelSlot (model_slot.h); the loop takes it, swaps it in and
// publishes TT_MODEL_STATUS "accepted" itself (rt/live_models.h). A refusal is counted
// (stats(k), in TT_LOOP_STATS), reported on stderr at most once a second per channel
// (inbound_stats.h) and queued for the loop to publish on TT_MODEL_STATUS (PopRefusal); a model
// that passed but was replaced by a newer one before the loop took it is refused as
// "superseded". The model in use never changes on a refusal.
//
// Adding a kind: its message type (msgs/<kind>_model_t.lcm, starting with the common header),
// one decode/validate/build function, and one ModelKind in the registration (rt/live_models.cc).

#include <lcm/lcm.h>

#include <atomic>
#include <cstdint>
#include <cstdio>
#include <functional>
#include <memory>
#include <string>
#include <thread>
#include <vector>

#include "common/spsc_ring.h"
#include "wire/inbound_stats.h"
#include "wire/message_auth.h"
#include "wire/model_header.h"
#include "wire/model_slot.h"

namespace ttbot::wire {

/// One kind of model: where it comes from, its bound, and how its bytes become a built model.
struct ModelKind {
  const char* name;       ///< as `ttbot model push KIND` names it, e.g. "racket_tracker"
  const char* channel;    ///< e.g. channels.h's kModelRacketTracker (must outlive the listener)
  int8_t kind;            ///< model_status_t::KIND_*
  uint64_t fingerprint;   ///< the message type's LCM hash (T::getHash())
  std::size_t max_bytes;  ///< larger messages are refused unread
  int64_t initial_version = 0;  ///< the version of the model in use at start
  /// Decodes, validates and builds an encoded message whose header passed (listener thread; may
  /// allocate and take milliseconds). Returns null and sets *reason to refuse it.
  std::function<std::unique_ptr<BuiltModel>(const uint8_t* data, std::size_t size, const ModelHeader& header,
                                            std::string* reason)>
      build;
};

/// A refusal for the loop to publish on TT_MODEL_STATUS.
struct ModelRefusal {
  int8_t kind;
  int64_t version;         ///< −1 when the message did not decode that far
  int64_t active_version;  ///< in use when refused
  char reason[160];        ///< NUL-terminated, truncated to fit
};

class ModelListener {
 public:
  /// Opens its own LCM instance on `url`, subscribes to every kind's channel and starts the
  /// thread. Throws std::runtime_error when LCM cannot be opened. The default policy asks no
  /// signature.
  ModelListener(const std::string& url, std::vector<ModelKind> kinds, std::FILE* log = stderr,
                const AuthPolicy& auth = {});
  ~ModelListener();
  ModelListener(const ModelListener&) = delete;
  ModelListener& operator=(const ModelListener&) = delete;

  int num_kinds() const { return static_cast<int>(kinds_.size()); }
  const ModelKind& kind(int k) const { return kinds_[k]->kind; }
  /// Index of the kind whose model_status_t::KIND_* is `kind`, or −1.
  int IndexOf(int8_t kind) const;
  const InboundStats& stats(int k) const { return kinds_[k]->stats; }
  /// Messages of kind k handled to the end (built and handed over, or refused).
  int64_t handled(int k) const { return kinds_[k]->handled.load(std::memory_order_acquire); }
  /// This listener's LCM instance (with memq:// the only one that reaches it, e.g. for tests).
  lcm_t* lcm() const { return lcm_; }

  // --- the loop's side: realtime safe (atomic operations only) ---
  /// The newest model of kind k built and not taken yet, or null. Retire it after the swap.
  BuiltModel* Take(int k) { return kinds_[k]->slot.Take(); }
  /// Hands back a taken object (now holding the model swapped out, freed on the listener
  /// thread) and records `version` as kind k's model in use.
  void Retire(int k, BuiltModel* old, int64_t version);
  int64_t active_version(int k) const { return kinds_[k]->active_version.load(std::memory_order_acquire); }
  /// The oldest refusal not yet published. False when none.
  bool PopRefusal(ModelRefusal* out) { return refusals_.Pop(out); }
  /// Refusals that found the queue full (a flood): counted and reported on stderr, not published.
  int64_t refusals_dropped() const { return refusals_dropped_.load(std::memory_order_relaxed); }

 private:
  struct Kind {
    Kind(ModelKind k, std::FILE* log, const AuthPolicy& auth)
        : kind(std::move(k)),
          stats(kind.channel, 1'000'000'000, log),
          verifier(kind.channel, auth),
          newest(kind.initial_version) {
      active_version.store(kind.initial_version);
    }
    ModelKind kind;
    InboundStats stats;
    MessageVerifier verifier;  // listener thread only
    ModelSlot slot;
    int64_t newest;  // listener thread only: the newest version that passed validation
    std::atomic<int64_t> active_version{0};
    std::atomic<int64_t> handled{0};
    lcm_subscription_t* subscription = nullptr;
    ModelListener* owner = nullptr;
  };
  static void OnMessage(const lcm_recv_buf_t* rbuf, const char* channel, void* kind);
  void Handle(Kind* k, const uint8_t* data, std::size_t size);
  void Refuse(Kind* k, int64_t version, const std::string& reason);
  void Loop();

  std::vector<std::unique_ptr<Kind>> kinds_;
  bool sign_models_ = false;
  lcm_t* lcm_ = nullptr;
  common::SpscRing<ModelRefusal> refusals_{256};
  std::atomic<int64_t> refusals_dropped_{0};
  std::atomic<bool> stop_{false};
  std::thread thread_;
};

}  // namespace ttbot::wire
