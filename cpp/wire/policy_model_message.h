#pragma once
// The learned reaction policy's model (decision/lspi_policy.h) on the wire and on disk:
// msgs/policy_model_t.lcm, channel TT_MODEL_POLICY; a model file is that message's LCM
// encoding, fingerprint included, so a file and a push pass the same checks.
//
// Decoding is validation: the checks run in this order, and the first that fails is the
// refusal's reason (it names the field) —
//   1. the header's type and kind, and the declared sizes, read from the raw bytes at their fixed
//      offsets (model_header.h) before anything is decoded: n_state 1..decision_t.STATE_SIZE,
//      n_centres 1..kMaxPolicyCentres, n_weights = 4 n_centres + 2 (the basis of
//      rbf_basis.py: one block per action and the two terminal indicators);
//   2. the LCM decode, which must consume the message exactly;
//   3. the checksum against the payload's canonical bytes (model_checksum.h);
//   4. the fields: state_index entries of the decision state, distinct; every number finite;
//      scale and sigma_s > 0; epsilon in [0, 1]; n_samples >= 0.
// The header's version is the listener's to check (wire/model_listener.h).

#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

#include <ttbot_msgs/policy_model_t.hpp>

#include "decision/lspi_policy.h"

namespace ttbot::wire {

inline constexpr int kMaxPolicyCentres = 4096;

/// Encoded size of a policy_model_t with these sizes (fingerprint included).
std::size_t PolicyModelEncodedBytes(int n_state, int n_centres);
/// Encoded size of the largest valid message: the listener's bound.
std::size_t PolicyModelMaxBytes();

/// The message of `model` with the given header (version from the argument); checksum computed here.
ttbot_msgs::policy_model_t PolicyModelMessage(const decision::LspiPolicyModel& model, int64_t version,
                                              int64_t utime);
/// The message's LCM encoding (what a model file holds).
std::vector<uint8_t> EncodePolicyModel(const ttbot_msgs::policy_model_t& msg);
/// CRC-32 of the message's payload in the canonical form (every array of its declared size).
uint32_t PolicyModelChecksum(const ttbot_msgs::policy_model_t& msg);

/// Decodes and validates an encoded message (checks 1-4 above). On success fills *model
/// (version from the header) and returns true; otherwise returns false and sets *reason.
bool DecodePolicyModel(const uint8_t* data, std::size_t size, decision::LspiPolicyModel* model, std::string* reason);

/// Reads a model file and decodes it as above; the reason starts with the path.
bool LoadPolicyModelFile(const std::string& path, decision::LspiPolicyModel* model, std::string* reason);

}  // namespace ttbot::wire
