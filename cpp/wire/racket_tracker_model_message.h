#pragma once
// The racket CRF tracker's model (perception/racket_tracker_model.h) on the wire:
// msgs/racket_tracker_model_t.lcm, channel TT_MODEL_RACKET_TRACKER.
//
// Decoding is validation: the checks run in this order, and the first that fails is the
// refusal's reason —
//   1. the declared bin count (read from the raw bytes, model_header.h) within 1..kMaxBins,
//      so nothing is allocated from an untrusted length;
//   2. the LCM decode, which must consume the message exactly (a truncated body or trailing
//      bytes are refused);
//   3. the checksum against the payload's canonical bytes (model_checksum.h);
//   4. every field as the YAML loader checks a model file: finite, within its range, and
//      RacketTrackerModel::Check() (alpha's size equals the palette's, window a multiple of the
//      grid step, ...).
// The header's kind and version are the listener's to check (wire/model_listener.h).

#include <cstddef>
#include <cstdint>
#include <string>

#include <ttbot_msgs/racket_tracker_model_t.hpp>

#include "perception/racket_tracker_model.h"

namespace ttbot::wire {

/// Most colour bins a model may have (the palette's own limit, RacketTrackerModel::Check).
inline constexpr int kMaxRacketTrackerBins = 255;

/// Encoded size of the largest valid message (kMaxRacketTrackerBins bins): the listener's bound.
std::size_t RacketTrackerModelMaxBytes();

/// The message of `model` with the given header; its checksum is computed here.
ttbot_msgs::racket_tracker_model_t RacketTrackerModelMessage(const perception::RacketTrackerModel& model,
                                                             int64_t version, int64_t utime);

/// CRC-32 of the message's payload in the canonical form (model_checksum.h). The message must
/// be consistent (palette and alpha of n_bins entries, each palette entry of 3).
uint32_t RacketTrackerModelChecksum(const ttbot_msgs::racket_tracker_model_t& msg);

/// Decodes and validates an encoded message as received (checks 1–4 above). On success fills
/// *model and returns true; otherwise returns false and sets *reason.
bool DecodeRacketTrackerModel(const uint8_t* data, std::size_t size, perception::RacketTrackerModel* model,
                              std::string* reason);

}  // namespace ttbot::wire
