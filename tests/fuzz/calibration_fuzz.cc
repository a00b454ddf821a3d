// A camera calibration file (OpenCV FileStorage, perception/calibration_io.h), as
// perception.calibration_dir's files are read: the bytes are the file's text. The only error
// allowed is the reader's std::runtime_error naming the file and key; a calibration it returns
// has positive image sizes and focal lengths, and a rotation.

#include <cmath>
#include <cstdint>
#include <stdexcept>
#include <string>

#include <Eigen/LU>

#include "perception/calibration_io.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, std::size_t size) {
  ttbot::perception::CameraModel c;
  try {
    c = ttbot::perception::ParseCalibration(std::string(reinterpret_cast<const char*>(data), size), "fuzz.yaml");
  } catch (const std::runtime_error&) {
    return 0;
  }
  const bool good = c.width > 0 && c.height > 0 && c.fx > 0 && c.fy > 0 && std::isfinite(c.cx) && std::isfinite(c.cy) &&
                    c.t.allFinite() && std::abs(c.R.determinant() - 1) < 1e-5;
  if (!good) __builtin_trap();
  return 0;
}
