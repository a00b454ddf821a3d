#include "rt/live_models.h"

#include "rt/gp_kind.h"
#include "rt/policy_kind.h"
#include "rt/racket_tracker_kind.h"
#include "rt/striking_kind.h"
#include "wire/channels.h"
#include "wire/robot_messages.h"

namespace ttbot::rt {

LiveModels::LiveModels(const std::string& url, const std::vector<models::CameraConfig>& opponent_cameras,
                       const robot::RacketTracking* racket, wire::Publisher* publisher, uint64_t seed,
                       const wire::AuthPolicy& auth)
    : publisher_(publisher) {
  std::vector<wire::ModelKind> kinds;
  kinds.push_back(RacketTrackerKind(opponent_cameras, racket && racket->uses_trackers()));
  kinds.push_back(GpKind());
  kinds.push_back(PolicyModelKind(seed));
  kinds.push_back(StrikingModelKind(seed));
  listener_ = std::make_unique<wire::ModelListener>(url, std::move(kinds), stderr, auth);
  racket_kind_ = listener_->IndexOf(ttbot_msgs::model_status_t::KIND_RACKET_TRACKER);
  gp_kind_ = listener_->IndexOf(ttbot_msgs::model_status_t::KIND_GP);
  policy_kind_ = listener_->IndexOf(ttbot_msgs::model_status_t::KIND_POLICY);
  striking_kind_ = listener_->IndexOf(ttbot_msgs::model_status_t::KIND_STRIKING);
  status_.reason.reserve(sizeof(wire::ModelRefusal::reason) + 32);
}

void LiveModels::BetweenFrames(const robot::SwappableParts& parts, double now) {
  const int64_t utime = wire::ToUtime(now);
  PublishRefusals(utime, publisher_);
  SwapRacketTracker(parts.racket_tracking, utime, publisher_);
  SwapTargetPredictor(parts.target_predictor, utime, publisher_);
  SwapPolicy(parts.policy, utime, publisher_);
  SwapSelector(parts.selector, utime, publisher_);
}

template <class Build, class T>
bool LiveModels::SwapOwned(int k, int8_t kind, std::unique_ptr<T> Build::*field, std::unique_ptr<T>* owner,
                           int64_t utime, wire::Publisher* publisher) {
  if (!owner) return false;
  wire::BuiltModel* m = listener_->Take(k);
  if (!m) return false;
  auto* built = static_cast<Build*>(m);  // this kind's build makes only these
  const int64_t version = built->version;
  owner->swap(built->*field);  // pointers only; m now holds the old object
  listener_->Retire(k, m, version);
  PublishAccepted(kind, version, utime, publisher);
  return true;
}

void LiveModels::SwapTargetPredictor(std::unique_ptr<prediction::TargetPredictor>* predictor, int64_t utime,
                                     wire::Publisher* publisher) {
  SwapOwned(gp_kind_, ttbot_msgs::model_status_t::KIND_GP, &GpBuild::predictor, predictor, utime, publisher);
}

bool LiveModels::SwapPolicy(std::unique_ptr<decision::PreparationPolicy>* policy, int64_t utime,
                            wire::Publisher* publisher) {
  if (!SwapOwned(policy_kind_, ttbot_msgs::model_status_t::KIND_POLICY, &PolicyBuild::policy, policy, utime, publisher))
    return false;
  policy_accepted_.fetch_add(1, std::memory_order_relaxed);
  return true;
}

int64_t LiveModels::policy_refused() const { return listener_->stats(policy_kind_).refused(); }

bool LiveModels::SwapSelector(std::unique_ptr<prediction::StrikingPointSelector>* selector, int64_t utime,
                              wire::Publisher* publisher) {
  if (!SwapOwned(striking_kind_, ttbot_msgs::model_status_t::KIND_STRIKING, &StrikingBuild::selector, selector, utime,
                 publisher))
    return false;
  striking_accepted_.fetch_add(1, std::memory_order_relaxed);
  return true;
}

int64_t LiveModels::striking_refused() const { return listener_->stats(striking_kind_).refused(); }

void LiveModels::PublishAccepted(int8_t kind, int64_t version, int64_t utime, wire::Publisher* publisher) {
  accepted_.fetch_add(1, std::memory_order_relaxed);
  status_.utime = utime;
  status_.kind = kind;
  status_.version = version;
  status_.accepted = true;
  status_.reason.clear();
  status_.active_version = version;
  publisher->Publish(wire::kModelStatus, status_);
}

void LiveModels::SwapRacketTracker(robot::RacketTracking* racket, int64_t utime, wire::Publisher* publisher) {
  // A frame set still in flight (realtime clock, the worker late): the model waits in its slot.
  if (!racket || racket->frame_set_in_flight()) return;
  wire::BuiltModel* m = listener_->Take(racket_kind_);
  if (!m) return;
  auto* built = static_cast<RacketTrackerBuild*>(m);  // this kind's build makes only these
  const int64_t version = built->version;
  // Cannot fail here: no frame set is in flight and the trackers were built for these cameras.
  const bool swapped = racket->SwapTrackers(&built->trackers, version);
  listener_->Retire(racket_kind_, m, racket->model_version());  // m now holds the old trackers
  if (!swapped) return;
  PublishAccepted(ttbot_msgs::model_status_t::KIND_RACKET_TRACKER, version, utime, publisher);
}

void LiveModels::PublishRefusals(int64_t utime, wire::Publisher* publisher) {
  wire::ModelRefusal r;
  for (int n = 0; n < kRefusalsPerTick && listener_->PopRefusal(&r); ++n) {
    status_.utime = utime;
    status_.kind = r.kind;
    status_.version = r.version;
    status_.accepted = false;
    status_.reason.assign(r.reason);
    status_.active_version = r.active_version;
    publisher->Publish(wire::kModelStatus, status_);
  }
}

void LiveModels::SizeInputs(ttbot_msgs::loop_stats_t* msg) const {
  const int n = 1 + listener_->num_kinds();
  msg->n_inputs = static_cast<int16_t>(n);
  msg->input_channel.resize(n);
  msg->input_channel[0] = wire::kControl;
  for (int k = 0; k < listener_->num_kinds(); ++k) msg->input_channel[k + 1] = listener_->kind(k).channel;
  msg->input_received.assign(n, 0);
  msg->input_refused.assign(n, 0);
}

void LiveModels::FillInputs(const wire::InboundStats& control, ttbot_msgs::loop_stats_t* msg) const {
  msg->input_received[0] = control.received();
  msg->input_refused[0] = control.refused();
  for (int k = 0; k < listener_->num_kinds(); ++k) {
    msg->input_received[k + 1] = listener_->stats(k).received();
    msg->input_refused[k + 1] = listener_->stats(k).refused();
  }
}

}  // namespace ttbot::rt
