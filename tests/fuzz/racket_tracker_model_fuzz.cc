// TT_MODEL_RACKET_TRACKER: DecodeRacketTrackerModel, its size, checksum and field checks
// (wire/racket_tracker_model_message.h). The bytes are a message as received on the channel;
// fuzz_kinds.h lets a message whose only fault is its checksum reach the field checks.
//
// Unlike the other model targets this one stops at the decoder: building the CRF trackers of a
// valid model takes ~15 ms under the sanitizers (the colour palette's lookup table), which would
// hold the target to ~60 executions a second. fuzz_model_listener builds every model it accepts.

#include <ttbot_msgs/racket_tracker_model_t.hpp>

#include "fuzz_kinds.h"
#include "wire/racket_tracker_model_message.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, std::size_t size) {
  auto decode = [](const uint8_t* d, std::size_t n) {
    ttbot::perception::RacketTrackerModel model;
    std::string reason;
    return ttbot::wire::DecodeRacketTrackerModel(d, n, &model, &reason) ? std::string() : reason;
  };
  ttbot::fuzz::RefuseFixingChecksum<ttbot_msgs::racket_tracker_model_t>(data, size, decode,
                                                                          ttbot::wire::RacketTrackerModelChecksum);
  return 0;
}
