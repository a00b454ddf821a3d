#include "kinematics/table_clearance.h"

#include <algorithm>
#include <cmath>

namespace ttbot::kinematics {

ClearanceViolation CheckTableClearance(const WamFrames& frames, const models::TableConfig& table,
                                       const models::RacketGeometry& racket, const TableClearance& c) {
  const double half_x = table.half_length() + c.footprint_margin, half_y = table.half_width() + c.footprint_margin;
  auto inside = [&](const Eigen::Vector3d& p, double clearance) {
    return std::abs(p.x()) <= half_x && std::abs(p.y()) <= half_y && p.z() <= table.height + clearance;
  };
  const int n_inner = std::clamp(c.segment_points, 0, kMaxClearanceSegmentPoints);
  using Part = ClearanceViolation::Part;

  for (int i = 1; i <= kWamDof; ++i) {
    const Eigen::Vector3d a = frames.frame[i - 1].translation(), b = frames.frame[i].translation();
    if (inside(b, c.link)) return {Part::kArm, i, b.z()};
    if ((b - a).squaredNorm() < 1e-18) continue;
    for (int m = 1; m <= n_inner; ++m) {
      const Eigen::Vector3d p = a + (b - a) * (static_cast<double>(m) / (n_inner + 1));
      if (inside(p, c.link)) return {Part::kArm, i, p.z()};
    }
  }
  // The disc between the octagon's corners sags by r (1 − cos(π/8)) below its chord.
  const double rim_clearance = c.racket + racket.half_thickness + racket.radius * (1.0 - std::cos(M_PI / 8));
  for (int r = 0; r < 8; ++r) {
    const Eigen::Vector3d p =
        frames.tool * (racket.radius * Eigen::Vector3d(std::cos(r * M_PI / 4), std::sin(r * M_PI / 4), 0.0));
    if (inside(p, rim_clearance)) return {Part::kRacket, r, p.z()};
  }
  const Eigen::Vector3d flange = frames.frame[kWamDof].translation(), centre = frames.tool.translation();
  for (int m = 1; m <= n_inner; ++m) {
    const Eigen::Vector3d p = flange + (centre - flange) * (static_cast<double>(m) / (n_inner + 1));
    if (inside(p, rim_clearance)) return {Part::kRacket, 8, p.z()};
  }
  return {};
}

}  // namespace ttbot::kinematics
