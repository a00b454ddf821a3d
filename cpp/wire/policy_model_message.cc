#include "wire/policy_model_message.h"

#include <ttbot_msgs/decision_t.hpp>
#include <ttbot_msgs/model_status_t.hpp>

#include "wire/model_checksum.h"
#include "wire/model_fields.h"
#include "wire/model_header.h"

namespace ttbot::wire {
namespace {

using Msg = ttbot_msgs::policy_model_t;

// Offsets of the payload's leading fields in the encoding (after the common header).
constexpr std::size_t kNStateAt = kModelHeaderBytes;
constexpr std::size_t kNCentresAt = kNStateAt + 4;
constexpr std::size_t kNWeightsAt = kNCentresAt + 4;
constexpr std::size_t kSizesEnd = kNWeightsAt + 4;

static_assert(ttbot_msgs::decision_t::STATE_SIZE == decision::kDecisionStateSize);

}  // namespace

std::size_t PolicyModelEncodedBytes(int n_state, int n_centres) {
  const std::size_t n = n_state, K = n_centres;
  const std::size_t doubles = 2 * n + K * n + 1 + (decision::kNumActions * K + 2) + 1;
  return kSizesEnd + 4 * n + 8 * doubles + 4;
}

std::size_t PolicyModelMaxBytes() { return PolicyModelEncodedBytes(decision::kDecisionStateSize, kMaxPolicyCentres); }

uint32_t PolicyModelChecksum(const Msg& m) {
  ModelChecksum c;
  for (int32_t v : {m.n_state, m.n_centres, m.n_weights}) c.Int32(v);
  for (int32_t v : m.state_index) c.Int32(v);
  c.Doubles(m.offset.begin(), m.offset.end());
  c.Doubles(m.scale.begin(), m.scale.end());
  for (const auto& row : m.centres) c.Doubles(row.begin(), row.end());
  c.Double(m.sigma_s);
  c.Doubles(m.weights.begin(), m.weights.end());
  c.Double(m.epsilon);
  c.Int32(m.n_samples);
  return c.value();
}

Msg PolicyModelMessage(const decision::LspiPolicyModel& model, int64_t version, int64_t utime) {
  Msg m{};
  m.utime = utime;
  m.kind = ttbot_msgs::model_status_t::KIND_POLICY;
  m.version = version;
  m.n_state = model.n_state();
  m.n_centres = model.n_centres();
  m.n_weights = static_cast<int32_t>(model.weights.size());
  m.state_index.assign(model.state_index.begin(), model.state_index.end());
  m.offset = VectorValues(model.offset);
  m.scale = VectorValues(model.scale);
  m.centres = MatrixRows(model.centres);
  m.sigma_s = model.sigma_s;
  m.weights = VectorValues(model.weights);
  m.epsilon = model.epsilon;
  m.n_samples = model.n_samples;
  m.checksum = PolicyModelChecksum(m);
  return m;
}

std::vector<uint8_t> EncodePolicyModel(const Msg& msg) { return EncodeMessage(msg); }

bool DecodePolicyModel(const uint8_t* data, std::size_t size, decision::LspiPolicyModel* model, std::string* reason) {
  // 1. The header and the declared sizes, from the raw bytes.
  if (!GoodModelHeader(data, size, kSizesEnd, static_cast<uint64_t>(Msg::getHash()), "policy_model_t",
                       ttbot_msgs::model_status_t::KIND_POLICY, "KIND_POLICY", reason))
    return false;
  const int32_t n = PeekInt32(data, kNStateAt), K = PeekInt32(data, kNCentresAt), nw = PeekInt32(data, kNWeightsAt);
  if (n < 1 || n > decision::kDecisionStateSize) {
    *reason = "n_state " + std::to_string(n) + " is out of range [1, " +
              std::to_string(decision::kDecisionStateSize) + "] (the decision state's size)";
    return false;
  }
  if (K < 1 || K > kMaxPolicyCentres) {
    *reason = "n_centres " + std::to_string(K) + " is out of range [1, " + std::to_string(kMaxPolicyCentres) + "]";
    return false;
  }
  if (nw != decision::kNumActions * K + 2) {
    *reason = "n_weights " + std::to_string(nw) + ": a basis of n_centres " + std::to_string(K) +
              " has 4 n_centres + 2 = " + std::to_string(decision::kNumActions * K + 2);
    return false;
  }
  // 2. LCM's decode, of exactly the bytes these sizes take.
  const std::size_t expected = PolicyModelEncodedBytes(n, K);
  if (size != expected) {
    *reason = std::string(size < expected ? "truncated" : "malformed") + ": " + std::to_string(size) +
              " bytes, a policy_model_t of n_state " + std::to_string(n) + ", n_centres " + std::to_string(K) +
              " has " + std::to_string(expected);
    return false;
  }
  Msg msg;
  if (!DecodeExactly(data, size, &msg, reason)) return false;
  // 3. The checksum.
  const uint32_t crc = PolicyModelChecksum(msg);
  if (msg.checksum != static_cast<int64_t>(crc)) {
    *reason = "checksum " + std::to_string(msg.checksum) + " != payload's " + std::to_string(crc);
    return false;
  }
  // 4. The fields, in message order.
  std::vector<bool> used_entry(decision::kDecisionStateSize, false);
  for (int i = 0; i < n; ++i) {
    const int32_t j = msg.state_index[i];
    if (j < 0 || j >= decision::kDecisionStateSize) {
      *reason = FieldAt("state_index", i) + " is " + std::to_string(j) + ", not an entry of the decision state (0.." +
                std::to_string(decision::kDecisionStateSize - 1) + ")";
      return false;
    }
    if (used_entry[j]) {
      *reason = FieldAt("state_index", i) + " repeats entry " + std::to_string(j);
      return false;
    }
    used_entry[j] = true;
  }
  if (!GoodFields("offset", msg.offset, false, reason) || !GoodFields("scale", msg.scale, true, reason) ||
      !GoodFieldRows("centres", msg.centres, false, reason) || !GoodField("sigma_s", msg.sigma_s, true, reason) ||
      !GoodFields("weights", msg.weights, false, reason) || !GoodField("epsilon", msg.epsilon, false, reason))
    return false;
  if (msg.epsilon < 0 || msg.epsilon > 1) {
    *reason = "epsilon is " + FieldNumber(msg.epsilon) + ", must be in [0, 1]";
    return false;
  }
  if (msg.n_samples < 0) {
    *reason = "n_samples " + std::to_string(msg.n_samples) + " is negative";
    return false;
  }
  decision::LspiPolicyModel m;
  m.version = msg.version;
  m.state_index.assign(msg.state_index.begin(), msg.state_index.end());
  m.offset = Eigen::Map<const Eigen::VectorXd>(msg.offset.data(), n);
  m.scale = Eigen::Map<const Eigen::VectorXd>(msg.scale.data(), n);
  RowsToMatrix(msg.centres, &m.centres);
  m.sigma_s = msg.sigma_s;
  m.weights = Eigen::Map<const Eigen::VectorXd>(msg.weights.data(), nw);
  m.epsilon = msg.epsilon;
  m.n_samples = msg.n_samples;
  *model = std::move(m);
  return true;
}

bool LoadPolicyModelFile(const std::string& path, decision::LspiPolicyModel* model, std::string* reason) {
  return LoadModelFile(path, PolicyModelMaxBytes(), "policy model", DecodePolicyModel, model, reason);
}

}  // namespace ttbot::wire
