#pragma once
// A camera's calibration moved rigidly (the `faults.miscalibrated_ball_camera` fault, see
// sim/imaging/camera_faults.h): what perception believes about a camera that was bumped after it
// was calibrated. With the true camera X_c = R X_w + t (centre C = −Rᵀ t), an offset o and a
// rotation vector w, both in the true camera's frame:
//   believed centre  C' = C + Rᵀ o
//   believed axes    R'ᵀ = Rᵀ Exp(w)   (the camera's axes turned by w about themselves)
//   so R' = Exp(−w) R and t' = −R' C'.
// Intrinsics and distortion are unchanged. ‖C' − C‖ = ‖o‖ and the angle between R and R' is ‖w‖.

#include <array>

#include "perception/camera_model.h"

namespace ttbot::sim {

perception::CameraModel Miscalibrate(const perception::CameraModel& truth, const std::array<double, 3>& offset_m,
                                     const std::array<double, 3>& rotation_deg);

}  // namespace ttbot::sim
