#include "rt/striking_kind.h"

#include <stdexcept>

#include <ttbot_msgs/model_status_t.hpp>
#include <ttbot_msgs/striking_model_t.hpp>

#include "common/yaml_archive.h"
#include "planning/configured_parts.h"
#include "prediction/learned_striking_selector.h"
#include "wire/channels.h"
#include "wire/striking_model_message.h"

namespace ttbot::rt {
namespace {

// The learned selector of a decoded database; throws std::invalid_argument as the database does.
std::unique_ptr<prediction::LearnedStrikingSelector> BuildSelector(const wire::StrikingModel& model, uint64_t seed) {
  auto s = std::make_unique<prediction::LearnedStrikingSelector>(model.config, seed);
  std::string reason;
  if (!s->database().Set(model.entries, &reason)) throw std::invalid_argument(reason);
  return s;
}

}  // namespace

uint64_t StrikingSeed(uint64_t run_seed, int64_t version) {
  return (run_seed ^ 0x5e1ec7ULL) * 0x9e3779b97f4a7c15ull ^ static_cast<uint64_t>(version);
}

wire::ModelKind StrikingModelKind(uint64_t run_seed) {
  wire::ModelKind k;
  k.name = "striking";
  k.channel = wire::kModelStriking;
  k.kind = ttbot_msgs::model_status_t::KIND_STRIKING;
  k.fingerprint = static_cast<uint64_t>(ttbot_msgs::striking_model_t::getHash());
  k.max_bytes = wire::StrikingModelMaxBytes();
  k.initial_version = 0;  // the selector in use at start
  k.build = [run_seed](const uint8_t* data, std::size_t size, const wire::ModelHeader& header,
                       std::string* reason) -> std::unique_ptr<wire::BuiltModel> {
    wire::StrikingModel model;
    if (!wire::DecodeStrikingModel(data, size, &model, reason)) return nullptr;
    auto built = std::make_unique<StrikingBuild>();
    try {
      built->selector = BuildSelector(model, StrikingSeed(run_seed, header.version));
    } catch (const std::invalid_argument& e) {
      *reason = std::string("invalid database: ") + e.what();
      return nullptr;
    }
    return built;
  };
  return k;
}

std::unique_ptr<prediction::StrikingPointSelector> StartSelector(const planning::StrikeConfig& c, uint64_t run_seed) {
  if (c.selector != planning::SelectorKind::kLearned) {
    if (!c.striking_model.empty())
      throw common::ConfigError("strike.striking_model: set, but strike.selector is not learned (it would be unused)");
    return planning::MakeConfiguredSelector(c);
  }
  if (c.striking_model.empty()) return planning::MakeConfiguredSelector(c, StrikingSeed(run_seed, 0));
  wire::StrikingModel model;
  std::string reason;
  if (!wire::LoadStrikingModelFile(c.striking_model, &model, &reason))
    throw common::ConfigError("strike.striking_model: " + reason);
  try {
    return BuildSelector(model, StrikingSeed(run_seed, 0));
  } catch (const std::invalid_argument& e) {
    throw common::ConfigError("strike.striking_model: " + c.striking_model + ": " + e.what());
  }
}

}  // namespace ttbot::rt
