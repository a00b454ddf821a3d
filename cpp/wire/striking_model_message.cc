#include "wire/striking_model_message.h"

#include <cmath>

#include <ttbot_msgs/model_status_t.hpp>

#include "wire/model_checksum.h"
#include "wire/model_fields.h"
#include "wire/model_header.h"

namespace ttbot::wire {
namespace {

using Msg = ttbot_msgs::striking_model_t;

constexpr std::size_t kCapacityAt = kModelHeaderBytes;
constexpr std::size_t kNEntriesAt = kCapacityAt + 4;
constexpr std::size_t kDimAt = kNEntriesAt + 4;
constexpr std::size_t kSizesEnd = kDimAt + 4;

}  // namespace

std::size_t StrikingModelEncodedBytes(int n_entries) {
  const std::size_t n = n_entries;
  return kSizesEnd + 8 * (3 * n + n + 3 + 1);
}

std::size_t StrikingModelMaxBytes() { return StrikingModelEncodedBytes(kMaxStrikingCapacity); }

uint32_t StrikingModelChecksum(const Msg& m) {
  ModelChecksum c;
  for (int32_t v : {m.capacity, m.n_entries, m.dim}) c.Int32(v);
  for (const auto& row : m.positions) c.Doubles(row.begin(), row.end());
  c.Doubles(m.rewards.begin(), m.rewards.end());
  c.Doubles(std::begin(m.sigma_h_inv2), std::end(m.sigma_h_inv2));
  c.Double(m.gamma);
  return c.value();
}

Msg StrikingModelMessage(const StrikingModel& model, int64_t version, int64_t utime) {
  Msg m{};
  m.utime = utime;
  m.kind = ttbot_msgs::model_status_t::KIND_STRIKING;
  m.version = version;
  m.capacity = model.config.capacity;
  m.n_entries = static_cast<int32_t>(model.entries.size());
  m.dim = 3;
  for (const auto& e : model.entries) {
    m.positions.push_back({e.pos.x(), e.pos.y(), e.pos.z()});
    m.rewards.push_back(e.reward);
  }
  for (int i = 0; i < 3; ++i) m.sigma_h_inv2[i] = model.config.sigma_h_inv2[i];
  m.gamma = model.config.gamma;
  m.checksum = StrikingModelChecksum(m);
  return m;
}

std::vector<uint8_t> EncodeStrikingModel(const Msg& msg) { return EncodeMessage(msg); }

bool DecodeStrikingModel(const uint8_t* data, std::size_t size, StrikingModel* model, std::string* reason) {
  // 1. The header and the declared sizes, from the raw bytes.
  if (!GoodModelHeader(data, size, kSizesEnd, static_cast<uint64_t>(Msg::getHash()), "striking_model_t",
                       ttbot_msgs::model_status_t::KIND_STRIKING, "KIND_STRIKING", reason))
    return false;
  const int32_t cap = PeekInt32(data, kCapacityAt), n = PeekInt32(data, kNEntriesAt), dim = PeekInt32(data, kDimAt);
  if (cap < 1 || cap > kMaxStrikingCapacity) {
    *reason = "capacity " + std::to_string(cap) + " is out of range [1, " + std::to_string(kMaxStrikingCapacity) + "]";
    return false;
  }
  if (n < 0 || n > cap) {
    *reason = "n_entries " + std::to_string(n) + (n < 0 ? " is negative" : " is more than U_N = capacity " + std::to_string(cap));
    return false;
  }
  if (dim != 3) {
    *reason = "dim " + std::to_string(dim) + ": the database's entries are 3-D striking positions";
    return false;
  }
  // 2. LCM's decode, of exactly the bytes these sizes take.
  const std::size_t expected = StrikingModelEncodedBytes(n);
  if (size != expected) {
    *reason = std::string(size < expected ? "truncated" : "malformed") + ": " + std::to_string(size) +
              " bytes, a striking_model_t of " + std::to_string(n) + " entries has " + std::to_string(expected);
    return false;
  }
  Msg msg;
  if (!DecodeExactly(data, size, &msg, reason)) return false;
  // 3. The checksum.
  const uint32_t crc = StrikingModelChecksum(msg);
  if (msg.checksum != static_cast<int64_t>(crc)) {
    *reason = "checksum " + std::to_string(msg.checksum) + " != payload's " + std::to_string(crc);
    return false;
  }
  // 4. The fields.
  const std::vector<double> sigma(std::begin(msg.sigma_h_inv2), std::end(msg.sigma_h_inv2));
  if (!GoodFieldRows("positions", msg.positions, false, reason) || !GoodFields("rewards", msg.rewards, false, reason) ||
      !GoodFields("sigma_h_inv2", sigma, true, reason) || !GoodField("gamma", msg.gamma, false, reason))
    return false;
  if (msg.gamma < 0) {
    *reason = "gamma is " + FieldNumber(msg.gamma) + ", must be >= 0";
    return false;
  }
  StrikingModel m;
  m.version = msg.version;
  m.config.capacity = cap;
  m.config.sigma_h_inv2 = Eigen::Vector3d(sigma[0], sigma[1], sigma[2]);
  m.config.gamma = msg.gamma;
  m.entries.resize(n);
  for (int i = 0; i < n; ++i) {
    m.entries[i].pos = Eigen::Vector3d(msg.positions[i][0], msg.positions[i][1], msg.positions[i][2]);
    m.entries[i].reward = msg.rewards[i];
  }
  *model = std::move(m);
  return true;
}

bool LoadStrikingModelFile(const std::string& path, StrikingModel* model, std::string* reason) {
  return LoadModelFile(path, StrikingModelMaxBytes(), "striking database", DecodeStrikingModel, model, reason);
}

}  // namespace ttbot::wire
