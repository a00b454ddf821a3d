#include "wire/racket_tracker_model_message.h"

#include <cstdio>
#include <stdexcept>

#include <ttbot_msgs/model_status_t.hpp>

#include "common/limits_check.h"
#include "wire/model_checksum.h"
#include "wire/model_header.h"

namespace ttbot::wire {

ttbot_msgs::racket_tracker_model_t RacketTrackerModelMessage(const perception::RacketTrackerModel& m, int64_t version,
                                                             int64_t utime) {
  ttbot_msgs::racket_tracker_model_t msg{};
  msg.utime = utime;
  msg.kind = ttbot_msgs::model_status_t::KIND_RACKET_TRACKER;
  msg.version = version;
  msg.n_bins = static_cast<int32_t>(m.palette.size());
  for (const auto& c : m.palette) msg.palette.push_back({c[0], c[1], c[2]});
  msg.alpha = m.alpha;
  msg.beta[0] = m.beta[0];
  msg.beta[1] = m.beta[1];
  msg.window_px = m.window_px;
  msg.step_px = m.step_px;
  msg.max_displacement_px = m.max_displacement_px;
  msg.colour_threshold = m.colour_threshold;
  msg.confidence_radius_px = m.confidence_radius_px;
  msg.checksum = RacketTrackerModelChecksum(msg);
  return msg;
}

std::size_t RacketTrackerModelMaxBytes() {
  ttbot_msgs::racket_tracker_model_t m{};
  m.n_bins = kMaxRacketTrackerBins;
  m.palette.assign(kMaxRacketTrackerBins, std::vector<double>(3, 0.0));
  m.alpha.assign(kMaxRacketTrackerBins, 0.0);
  return static_cast<std::size_t>(m.getEncodedSize());
}

uint32_t RacketTrackerModelChecksum(const ttbot_msgs::racket_tracker_model_t& msg) {
  ModelChecksum c;
  c.Int32(msg.n_bins);
  for (const auto& row : msg.palette) c.Doubles(row.begin(), row.end());
  c.Doubles(msg.alpha.begin(), msg.alpha.end());
  c.Doubles(std::begin(msg.beta), std::end(msg.beta));
  c.Int32(msg.window_px);
  c.Int32(msg.step_px);
  c.Int32(msg.max_displacement_px);
  c.Double(msg.colour_threshold);
  c.Double(msg.confidence_radius_px);
  return c.value();
}

bool DecodeRacketTrackerModel(const uint8_t* data, std::size_t size, perception::RacketTrackerModel* model,
                              std::string* reason) {
  // 1. The bin count, the only length of the message, from the raw bytes.
  if (size < kModelHeaderBytes + 4) {
    *reason = "truncated: " + std::to_string(size) + " bytes, shorter than the header";
    return false;
  }
  const int32_t n = PeekInt32(data, kModelHeaderBytes);
  if (n < 1 || n > kMaxRacketTrackerBins) {
    *reason = "n_bins " + std::to_string(n) + " is out of range [1, " + std::to_string(kMaxRacketTrackerBins) + "]";
    return false;
  }
  // 2. LCM's decode, now bounded by n.
  ttbot_msgs::racket_tracker_model_t msg;
  const int used = msg.decode(data, 0, static_cast<int>(size));
  if (used < 0) {
    *reason = "undecodable: " + std::to_string(size) + " bytes do not hold a racket_tracker_model_t of " +
              std::to_string(n) + " bins (truncated?)";
    return false;
  }
  if (static_cast<std::size_t>(used) != size) {
    *reason = "malformed: " + std::to_string(size - used) + " bytes after the end of the message";
    return false;
  }
  // 3. The checksum.
  const uint32_t crc = RacketTrackerModelChecksum(msg);
  if (msg.checksum != static_cast<int64_t>(crc)) {
    char text[96];
    std::snprintf(text, sizeof text, "checksum 0x%llx does not match the payload's 0x%08x",
                  static_cast<unsigned long long>(msg.checksum), crc);
    *reason = text;
    return false;
  }
  // 4. The fields, as a model file is checked.
  perception::RacketTrackerModel m;
  m.palette.resize(n);
  for (int k = 0; k < n; ++k) m.palette[k] = {msg.palette[k][0], msg.palette[k][1], msg.palette[k][2]};
  m.alpha = msg.alpha;
  m.beta = {msg.beta[0], msg.beta[1]};
  m.window_px = msg.window_px;
  m.step_px = msg.step_px;
  m.max_displacement_px = msg.max_displacement_px;
  m.colour_threshold = msg.colour_threshold;
  m.confidence_radius_px = msg.confidence_radius_px;
  try {
    common::CheckLimits(m);
  } catch (const std::invalid_argument& e) {
    *reason = std::string("invalid model: ") + e.what();
    return false;
  }
  *model = std::move(m);
  return true;
}

}  // namespace ttbot::wire
