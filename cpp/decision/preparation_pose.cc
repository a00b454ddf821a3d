#include "decision/preparation_pose.h"

#include <cstring>
#include <stdexcept>
#include <string>

namespace ttbot::decision {

const char* PreparationPoseName(PreparationPose pose) {
  switch (pose) {
    case PreparationPose::kForehand: return "forehand";
    case PreparationPose::kMiddle: return "middle";
    case PreparationPose::kBackhand: return "backhand";
    case PreparationPose::kNone: break;
  }
  return "none";
}

PreparationPose ParsePreparationPose(const char* name) {
  if (std::strcmp(name, "forehand") == 0) return PreparationPose::kForehand;
  if (std::strcmp(name, "middle") == 0) return PreparationPose::kMiddle;
  if (std::strcmp(name, "backhand") == 0) return PreparationPose::kBackhand;
  throw std::invalid_argument(std::string("preparation pose must be forehand, middle or backhand, got '") + name + "'");
}

void RegionConfig::Check() const {
  if (!(forehand_below_y < backhand_above_y))
    throw std::invalid_argument("forehand_below_y must be below backhand_above_y");
}

}  // namespace ttbot::decision
