#pragma once
// The hand-off of a built model between the listener thread, which decodes, validates and
// builds it (allocating freely), and the loop, which swaps it in between two uses without
// allocating, freeing or blocking:
//
//   listener:  Offer(fresh)            a newer model replaces one not yet taken; the older one
//                                      comes back to the listener to be refused and freed
//   loop:      m = Take()              between ticks' uses: the model to swap in, or null
//              ... swap m's contents with the model in use ...
//              Retire(m)               m (now holding the old model) goes back to the listener
//   listener:  FreeRetired()           frees it, off the loop
// Take returns null while the last retired object has not been freed yet, so one pending and
// one retired object are all that ever exist. Each step is one atomic exchange: lock-free.

#include <atomic>
#include <cstdint>
#include <memory>

namespace ttbot::wire {

/// A model built off the loop, ready to be swapped in. Each kind derives its own.
struct BuiltModel {
  virtual ~BuiltModel() = default;
  int64_t version = 0;
};

class ModelSlot {
 public:
  ModelSlot() = default;
  ~ModelSlot() {
    delete pending_.exchange(nullptr);
    delete retired_.exchange(nullptr);
  }
  ModelSlot(const ModelSlot&) = delete;
  ModelSlot& operator=(const ModelSlot&) = delete;

  /// Listener: makes `fresh` the model to swap in next. Returns the one it replaces, if the loop
  /// had not taken that yet (to be refused as superseded), else null.
  std::unique_ptr<BuiltModel> Offer(std::unique_ptr<BuiltModel> fresh) {
    return std::unique_ptr<BuiltModel>(pending_.exchange(fresh.release(), std::memory_order_acq_rel));
  }
  /// Listener: frees what the loop handed back. Returns whether there was something.
  bool FreeRetired() {
    BuiltModel* r = retired_.exchange(nullptr, std::memory_order_acq_rel);
    delete r;
    return r != nullptr;
  }

  /// Loop (realtime safe): the model to swap in, or null (none, or the last one retired is
  /// still to be freed). The caller must Retire it after the swap.
  BuiltModel* Take() {
    if (retired_.load(std::memory_order_acquire) != nullptr) return nullptr;
    return pending_.exchange(nullptr, std::memory_order_acq_rel);
  }
  /// Loop (realtime safe): hands back a taken object (now holding the model swapped out).
  void Retire(BuiltModel* old) { retired_.store(old, std::memory_order_release); }

  bool has_pending() const { return pending_.load(std::memory_order_acquire) != nullptr; }

 private:
  std::atomic<BuiltModel*> pending_{nullptr};
  std::atomic<BuiltModel*> retired_{nullptr};
};

}  // namespace ttbot::wire
