#pragma once
// The three preparation poses of the anticipation paper (Wang et al. 2011, Fig. 1) and the
// regions of the virtual hitting plane each one is designed for. The robot faces +x; its
// right-hand (forehand) side is y < 0.

#include <array>
#include <cstdint>

#include "common/enum_names.h"

#include "common/serialize.h"

namespace ttbot::decision {

/// Values match ttbot_msgs::strike_plan_t::POSE_*.
enum class PreparationPose : int8_t { kNone = -1, kForehand = 0, kMiddle = 1, kBackhand = 2 };
/// The names a config may give (kNone is not one).
inline const auto& EnumNames(PreparationPose) {
  static constexpr std::array<common::EnumName<PreparationPose>, 3> k = {
      {{PreparationPose::kForehand, "forehand"}, {PreparationPose::kMiddle, "middle"}, {PreparationPose::kBackhand, "backhand"}}};
  return k;
}

const char* PreparationPoseName(PreparationPose pose);
/// "forehand" | "middle" | "backhand"; throws std::invalid_argument otherwise.
PreparationPose ParsePreparationPose(const char* name);

/// Borders between the regions, as y on the virtual hitting plane [m].
struct RegionConfig {
  double forehand_below_y = -0.25;  ///< y < this: forehand region
  double backhand_above_y = 0.25;   ///< y > this: backhand region; in between: middle

  /// The region (and so the pose designed for it) that contains a hitting point at y.
  PreparationPose RegionOf(double y) const {
    if (y < forehand_below_y) return PreparationPose::kForehand;
    if (y > backhand_above_y) return PreparationPose::kBackhand;
    return PreparationPose::kMiddle;
  }

  void Check() const;

  template <class A> void Serialize(A* a) {
    using common::Limits;
    a->Visit("forehand_below_y", &forehand_below_y, "hitting points with y below this are forehand [m]",
             Limits::Range(-2, 2));
    a->Visit("backhand_above_y", &backhand_above_y, "hitting points with y above this are backhand [m]",
             Limits::Range(-2, 2));
  }
};

}  // namespace ttbot::decision
