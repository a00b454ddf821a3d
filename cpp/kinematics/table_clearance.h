#pragma once
// Is the arm clear of the table? One configuration's forward-kinematics frames against the
// table's keep-out volume: the playing surface's footprint grown by `footprint_margin` on every
// side, from the floor up to the surface plus a clearance (world frame, models/table.h).
//
// Checked points: each link's end (frames 1..7) and `segment_points` interior points of the
// segment from the previous frame (the link axes; the clearance must cover the link's radius);
// the racket's rim (8 points of the blade disc) and the handle's interior points from the flange
// to the blade centre, with the racket clearance grown by the blade's half thickness and the sag
// of the octagon's chord, so that the disc itself keeps the clearance.
//
// Shared by the plan checks (planning/plan_checks.h, every sample of a planned movement) and the
// safety supervisor (control/safety_supervisor.h, every control tick on the measured joints).
// Allocation-free.

#include "kinematics/wam_dh.h"
#include "models/racket_geometry.h"
#include "models/table.h"

namespace ttbot::kinematics {

struct TableClearance {
  double link = 0.08;              ///< arm points above the surface [m]
  double racket = 0.01;            ///< racket disc above the surface [m]
  double footprint_margin = 0.05;  ///< added to the footprint on every side [m]
  int segment_points = 3;          ///< interior points per link segment and along the handle
};

struct ClearanceViolation {
  enum class Part : int8_t { kNone = 0, kArm = 1, kRacket = 2 };
  Part part = Part::kNone;
  int index = -1;    ///< link 1..7, or rim point 0..7 and 8 for the handle
  double z = 0.0;    ///< the offending point's height [m]
  explicit operator bool() const { return part != Part::kNone; }
};

inline constexpr int kMaxClearanceSegmentPoints = 16;

/// The first point of `frames` inside the keep-out volume (links 1..7 in order, then the rim,
/// then the handle), or none.
ClearanceViolation CheckTableClearance(const WamFrames& frames, const models::TableConfig& table,
                                       const models::RacketGeometry& racket, const TableClearance& clearance);

}  // namespace ttbot::kinematics
