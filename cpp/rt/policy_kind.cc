#include "rt/policy_kind.h"

#include <stdexcept>

#include <ttbot_msgs/model_status_t.hpp>
#include <ttbot_msgs/policy_model_t.hpp>

#include "decision/lspi_policy.h"
#include "wire/channels.h"
#include "wire/policy_model_message.h"

namespace ttbot::rt {

uint64_t PolicySeed(uint64_t run_seed, int64_t version) {
  return run_seed * 0x9e3779b97f4a7c15ull ^ static_cast<uint64_t>(version);
}

wire::ModelKind PolicyModelKind(uint64_t run_seed) {
  wire::ModelKind k;
  k.name = "policy";
  k.channel = wire::kModelPolicy;
  k.kind = ttbot_msgs::model_status_t::KIND_POLICY;
  k.fingerprint = static_cast<uint64_t>(ttbot_msgs::policy_model_t::getHash());
  k.max_bytes = wire::PolicyModelMaxBytes();
  k.initial_version = 0;  // the policy in use at start
  k.build = [run_seed](const uint8_t* data, std::size_t size, const wire::ModelHeader& header,
                       std::string* reason) -> std::unique_ptr<wire::BuiltModel> {
    decision::LspiPolicyModel model;
    if (!wire::DecodePolicyModel(data, size, &model, reason)) return nullptr;
    auto built = std::make_unique<PolicyBuild>();
    try {
      built->policy = std::make_unique<decision::LspiPolicy>(model, PolicySeed(run_seed, header.version));
    } catch (const std::invalid_argument& e) {
      *reason = std::string("invalid model: ") + e.what();
      return nullptr;
    }
    return built;
  };
  return k;
}

}  // namespace ttbot::rt
