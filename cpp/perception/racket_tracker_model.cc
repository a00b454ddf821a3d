#include "perception/racket_tracker_model.h"

#include <cmath>
#include <stdexcept>

#include "common/atomic_file.h"
#include "common/shipped_file.h"
#include "common/yaml_archive.h"

namespace ttbot::perception {

void RacketTrackerModel::Check() const {
  if (palette.empty() || palette.size() > 255) throw std::invalid_argument("palette: needs 1 to 255 centres");
  for (std::size_t k = 0; k < palette.size(); ++k)
    if (!(palette[k][1] >= 0 && palette[k][1] <= 1 && palette[k][2] >= 0 && palette[k][2] <= 1))
      throw std::invalid_argument("palette[" + std::to_string(k) + "]: s and v must lie in [0, 1]");
  if (alpha.size() != palette.size())
    throw std::invalid_argument("alpha: has " + std::to_string(alpha.size()) + " weights for " +
                                std::to_string(palette.size()) + " palette bins");
  if (window_px % step_px != 0) throw std::invalid_argument("window_px: must be a multiple of step_px");
  if (max_displacement_px % step_px != 0)
    throw std::invalid_argument("max_displacement_px: must be a multiple of step_px");
}

RacketTrackerModel LoadRacketTrackerModel(const std::string& path) {
  RacketTrackerModel m;
  m.palette.clear();
  m.alpha.clear();
  common::LoadYamlFile(path, &m);  // runs Check() and names the file
  return m;
}

void SaveRacketTrackerModel(const std::string& path, const RacketTrackerModel& model) {
  model.Check();
  common::WriteFileAtomically(
      path, "# Racket CRF tracker model (perception/racket_tracker_model.h), written by ttbot train-racket\n" +
                common::ToYaml(model));
}

std::string DefaultRacketTrackerModelPath() {
  try {
    return common::ShippedFilePath("racket_tracker.yaml");
  } catch (const std::runtime_error& e) {
    throw std::runtime_error(std::string("the racket tracker's model: ") + e.what() +
                             "\n(or name a model file in perception.racket.tracker_model)");
  }
}

}  // namespace ttbot::perception
