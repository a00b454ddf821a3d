#include "wire/model_listener.h"

#include <cstdio>
#include <cstring>
#include <stdexcept>

namespace ttbot::wire {

ModelListener::ModelListener(const std::string& url, std::vector<ModelKind> kinds, std::FILE* log,
                             const AuthPolicy& auth)
    : sign_models_(auth.sign_models) {
  lcm_ = lcm_create(url.empty() ? nullptr : url.c_str());
  if (!lcm_) throw std::runtime_error("model listener: cannot open LCM with URL '" + url + "'");
  for (ModelKind& k : kinds) {
    kinds_.push_back(std::make_unique<Kind>(std::move(k), log, auth));
    Kind* kind = kinds_.back().get();
    kind->owner = this;
    kind->subscription = lcm_subscribe(lcm_, kind->kind.channel, &ModelListener::OnMessage, kind);
  }
  thread_ = std::thread([this] { Loop(); });
}

ModelListener::~ModelListener() {
  stop_.store(true);
  if (thread_.joinable()) thread_.join();
  for (auto& k : kinds_) lcm_unsubscribe(lcm_, k->subscription);
  lcm_destroy(lcm_);
}

int ModelListener::IndexOf(int8_t kind) const {
  for (int k = 0; k < num_kinds(); ++k)
    if (kinds_[k]->kind.kind == kind) return k;
  return -1;
}

void ModelListener::Loop() {
  while (!stop_.load()) {
    lcm_handle_timeout(lcm_, 50);
    for (auto& k : kinds_) {
      k->slot.FreeRetired();  // the model the loop swapped out, freed here and not in a tick
      k->stats.ReportSuppressed();
    }
  }
}

void ModelListener::Retire(int k, BuiltModel* old, int64_t version) {
  kinds_[k]->active_version.store(version, std::memory_order_release);
  kinds_[k]->slot.Retire(old);
}

void ModelListener::OnMessage(const lcm_recv_buf_t* rbuf, const char*, void* user) {
  auto* k = static_cast<Kind*>(user);
  k->owner->Handle(k, static_cast<const uint8_t*>(rbuf->data), rbuf->data_size);
  k->handled.fetch_add(1, std::memory_order_release);
}

void ModelListener::Handle(Kind* k, const uint8_t* data, std::size_t size) {
  const ModelKind& kind = k->kind;
  k->stats.Received();
  AuthTrailer trailer;  // its bytes are not the model's: the bound is on the encoding
  const std::size_t encoding_size = ParseAuthTrailer(data, size, &trailer) ? trailer.payload_size : size;
  if (encoding_size > kind.max_bytes)
    return Refuse(k, -1, "too large: " + std::to_string(encoding_size) + " bytes, a " + kind.name +
                             " model has at most " + std::to_string(kind.max_bytes));
  const AuthVerdict auth = k->verifier.Check(data, size, &size);
  if (AuthRefuses(auth, sign_models_)) {
    ModelHeader unchecked;
    return Refuse(k, PeekModelHeader(data, size, &unchecked) ? unchecked.version : -1, AuthVerdictText(auth));
  }
  ModelHeader h;
  if (!PeekModelHeader(data, size, &h))
    return Refuse(k, -1, "truncated: " + std::to_string(size) + " bytes, shorter than a model header");
  if (h.fingerprint != kind.fingerprint) {
    char text[96];
    std::snprintf(text, sizeof text, "not a %s model message (type fingerprint 0x%016llx)", kind.name,
                  static_cast<unsigned long long>(h.fingerprint));
    return Refuse(k, -1, text);
  }
  if (h.kind != kind.kind)
    return Refuse(k, h.version, "kind " + std::to_string(h.kind) + " on " + kind.channel + ", which carries kind " +
                                    std::to_string(kind.kind));
  if (h.version <= k->newest)
    return Refuse(k, h.version, "version " + std::to_string(h.version) + " is not newer than " +
                                    std::to_string(k->newest));
  std::string reason;
  std::unique_ptr<BuiltModel> built;
  try {
    built = kind.build(data, size, h, &reason);
  } catch (const std::exception& e) {  // e.g. std::bad_alloc while building: refused, not fatal
    reason = std::string("cannot build it: ") + e.what();
  }
  if (!built) return Refuse(k, h.version, reason.empty() ? "refused by its kind's validation" : reason);
  built->version = h.version;
  k->newest = h.version;
  if (std::unique_ptr<BuiltModel> superseded = k->slot.Offer(std::move(built)))
    Refuse(k, superseded->version,
           "superseded by version " + std::to_string(h.version) + " before it was swapped in");
}

void ModelListener::Refuse(Kind* k, int64_t version, const std::string& reason) {
  k->stats.Refused(reason);
  ModelRefusal r{};
  r.kind = k->kind.kind;
  r.version = version;
  r.active_version = k->active_version.load(std::memory_order_acquire);
  std::strncpy(r.reason, reason.c_str(), sizeof r.reason - 1);
  if (!refusals_.Push(r)) refusals_dropped_.fetch_add(1, std::memory_order_relaxed);
}

}  // namespace ttbot::wire
