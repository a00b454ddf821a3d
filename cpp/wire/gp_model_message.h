#pragma once
// The GP target predictor's model (prediction/gp_target_predictor.h) on the wire and on disk:
// msgs/gp_target_model_t.lcm, channel TT_MODEL_GP; a model file is that message's LCM encoding,
// fingerprint included, so a file and a push pass the same checks.
//
// Decoding is validation: the checks run in this order, and the first that fails is the
// refusal's reason (it names the field) —
//   1. the declared sizes, read from the raw bytes at their fixed offsets (model_header.h) before
//      anything is decoded, so that a huge declared array never allocates: feature_set
//      FEATURES_STROKE with n_inputs 15 or FEATURES_STROKE_SWING with 16, n_train 1..kMaxGpTrain, n_inducing 1..kMaxGpInducing,
//      n_blocks 1..n_train, and n_var_bins 0..kMaxGpVarBins at the offset those fix;
//   2. the LCM decode, which must consume the message exactly (a truncated body or trailing
//      bytes are refused);
//   3. the checksum against the payload's canonical bytes (model_checksum.h): every field after
//      `checksum`, in message order, int8 as 1 byte, int32 little-endian, doubles little-endian
//      binary64, arrays row-major;
//   4. the fields: every number finite; input_scale, block_scale, length_scale, signal_var,
//      noise_var > 0; jitter >= 0; block_of within 0..n_blocks-1, every block non-empty and of at
//      most kMaxGpBlock samples (a block's exact covariance is n_b^2); the calibration's
//      var_bin_start strictly increasing and var_scale > 0.
// The header's kind and version are the listener's to check (wire/model_listener.h). Building
// the predictor (Cholesky factorisations) is the caller's next step and may still refuse.

#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

#include <ttbot_msgs/gp_target_model_t.hpp>

#include "prediction/gp_target_predictor.h"

namespace ttbot::wire {

inline constexpr int kMaxGpTrain = 200000;
inline constexpr int kMaxGpInducing = 4096;
inline constexpr int kMaxGpBlock = 4096;
inline constexpr int kMaxGpVarBins = 64;

/// Encoded size of a gp_target_model_t with these sizes (fingerprint included).
std::size_t GpModelEncodedBytes(int n_inputs, int n_train, int n_inducing, int n_blocks, int n_var_bins = 0);
/// Encoded size of the largest valid message: the listener's bound.
std::size_t GpModelMaxBytes();

/// The message of `model` with the given header (version from the argument, not the struct);
/// its checksum is computed here.
ttbot_msgs::gp_target_model_t GpModelMessage(const prediction::GpTargetModel& model, int64_t version, int64_t utime);
/// The message's LCM encoding (what a model file holds).
std::vector<uint8_t> EncodeGpModel(const ttbot_msgs::gp_target_model_t& msg);

/// CRC-32 of the message's payload in the canonical form. The message must be consistent
/// (every array of its declared size).
uint32_t GpModelChecksum(const ttbot_msgs::gp_target_model_t& msg);

/// Decodes and validates an encoded message (checks 1-4 above). On success fills *model
/// (version from the header) and returns true; otherwise returns false and sets *reason.
bool DecodeGpModel(const uint8_t* data, std::size_t size, prediction::GpTargetModel* model, std::string* reason);

/// Reads a model file and decodes it as above; the reason starts with the path.
bool LoadGpModelFile(const std::string& path, prediction::GpTargetModel* model, std::string* reason);

}  // namespace ttbot::wire
