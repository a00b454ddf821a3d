#pragma once
// The striking-point database (prediction/striking_database.h) on the wire and on disk:
// msgs/striking_model_t.lcm, channel TT_MODEL_STRIKING; a database file is that message's LCM
// encoding, fingerprint included, so a file and a push pass the same checks.
//
// Decoding is validation: the checks run in this order, and the first that fails is the
// refusal's reason (it names the field) —
//   1. the header's type and kind, and the declared sizes, read from the raw bytes at their fixed
//      offsets (model_header.h) before anything is decoded: capacity 1..kMaxStrikingCapacity,
//      n_entries 0..capacity ("more than U_N entries"), dim = 3 (striking positions);
//   2. the LCM decode, which must consume the message exactly;
//   3. the checksum against the payload's canonical bytes (model_checksum.h);
//   4. the fields: every position and reward finite; sigma_h_inv2 finite and > 0; gamma finite
//      and >= 0 (0: no exploration, the ablation; the paper's gamma is > 0).
// The header's version is the listener's to check (wire/model_listener.h).

#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

#include <ttbot_msgs/striking_model_t.hpp>

#include "prediction/striking_database.h"

namespace ttbot::wire {

inline constexpr int kMaxStrikingCapacity = 10000;

/// A database as the message carries it: its parameters and entries.
struct StrikingModel {
  int64_t version = 0;
  prediction::StrikingDatabaseConfig config;
  std::vector<prediction::StrikingEntry> entries;
};

/// Encoded size of a striking_model_t with n entries (fingerprint included).
std::size_t StrikingModelEncodedBytes(int n_entries);
/// Encoded size of the largest valid message: the listener's bound.
std::size_t StrikingModelMaxBytes();

/// The message of `model` with the given header; checksum computed here.
ttbot_msgs::striking_model_t StrikingModelMessage(const StrikingModel& model, int64_t version, int64_t utime);
std::vector<uint8_t> EncodeStrikingModel(const ttbot_msgs::striking_model_t& msg);
/// CRC-32 of the message's payload in the canonical form.
uint32_t StrikingModelChecksum(const ttbot_msgs::striking_model_t& msg);

/// Decodes and validates (checks 1-4 above); false with *reason on the first failure.
bool DecodeStrikingModel(const uint8_t* data, std::size_t size, StrikingModel* model, std::string* reason);
/// Reads a database file and decodes it as above; the reason starts with the path.
bool LoadStrikingModelFile(const std::string& path, StrikingModel* model, std::string* reason);

}  // namespace ttbot::wire
