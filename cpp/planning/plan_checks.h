#pragma once
// Feasibility and safety of a joint-space plan (issue 3, item 6), before it is executed.
//
//   feasible  every joint's peak |q̇| and |q̈| over [0, T] (Quintic::Peaks, analytic) is within
//             velocity_fraction · WamConfig::velocity_limit and
//             acceleration_fraction · WamConfig::acceleration_limit. An infeasible plan is still
//             executed; the motors' torque limits decide in physics.
//   safe      at every sample t_k = k · sample_step (k = 0, 1, …, plus t = T itself):
//             - joint_lower + joint_margin ≤ q_j(t_k) ≤ joint_upper − joint_margin;
//             - no arm point and no racket point inside the table's keep-out volume
//                 |x| ≤ length/2 + footprint_margin,  |y| ≤ width/2 + footprint_margin,
//                 z ≤ height + clearance
//               (world frame, table.h), i.e. nothing below the playing surface plus a clearance
//               while over the table's (slightly enlarged) footprint; that includes the inside
//               of the table top and the space under it, which the arm never has business in.
//             An unsafe plan is refused.
//
// Points, from WamForwardKinematics at each sample:
//   arm     the origins of DH frames 1..7 and segment_points evenly spaced interior points
//           on each segment between consecutive distinct origins (link i: frame i−1 → frame i);
//           clearance = link_clearance, which must cover the link's radius (the scene's
//           capsules are 0.04–0.06 m).
//   racket  8 points of the blade's rim, r (cos kπ/4, sin kπ/4, 0) in the blade frame (the
//           lowest point of a disc is on its rim), and segment_points interior points of the
//           handle (flange → blade centre); clearance = racket_clearance + half_thickness +
//           radius (1 − cos π/8). The two added terms make the 8-point rim conservative for the
//           solid disc: the lowest point of a circle is at most r (1 − cos π/8) below the lowest
//           of 8 equally spaced rim points, and the faces lie half_thickness off the rim's
//           plane. So at each sample the racket disc is at least racket_clearance above the
//           surface when over the footprint. The handle is thin (13 mm) and shares that
//           clearance rather than the links' (it would otherwise forbid the blade what the
//           racket clearance allows).
// Between samples a point moving at speed v can dip by up to v · sample_step / 2 unseen; the
// clearances should cover that (defaults: 4 ms step, ~5 m/s racket ⇒ 1 cm).
//
// The first problem found is reported: safety problems (earliest sample; joint limits before
// geometry) take precedence over feasibility problems. Allocation-free.

#include "kinematics/table_clearance.h"
#include <cstdint>

#include "common/serialize.h"
#include "models/racket_geometry.h"
#include "models/table.h"
#include "models/wam_config.h"
#include "planning/quintic.h"

namespace ttbot::planning {

struct PlanLimitsConfig {
  double velocity_fraction = 1.0;      ///< of WamConfig::velocity_limit a plan may use
  double acceleration_fraction = 1.0;  ///< of WamConfig::acceleration_limit a plan may use
  double joint_margin = 0.05;          ///< [rad] kept from each joint limit
  double link_clearance = 0.08;        ///< [m] arm points above the table surface
  double racket_clearance = 0.01;      ///< [m] racket disc above the table surface
  double footprint_margin = 0.05;      ///< [m] added to the table's footprint on every side
  double sample_step = 0.004;          ///< [s] time between safety samples
  int segment_points = 3;              ///< interior points per link segment (≤ kMaxSegmentPoints)

  static constexpr int kMaxSegmentPoints = kinematics::kMaxClearanceSegmentPoints;

  template <class A> void Serialize(A* a) {
    using common::Limits;
    a->Visit("velocity_fraction", &velocity_fraction, "fraction of the joint velocity limit a plan may use [1]", Limits::Range(0.01, 2.0));
    a->Visit("acceleration_fraction", &acceleration_fraction, "fraction of the joint acceleration limit a plan may use [1]", Limits::Range(0.01, 2.0));
    a->Visit("joint_margin", &joint_margin, "margin kept from each joint limit [rad]", Limits::Range(0.0, 0.5));
    a->Visit("link_clearance", &link_clearance, "clearance of arm points (link axes) above the table surface [m]", Limits::Range(0.0, 0.5));
    a->Visit("racket_clearance", &racket_clearance, "clearance of the racket disc above the table surface [m]", Limits::Range(0.0, 0.5));
    a->Visit("footprint_margin", &footprint_margin, "margin added to the table footprint on every side [m]", Limits::Range(0.0, 0.5));
    a->Visit("sample_step", &sample_step, "time between safety samples of a plan [s]", Limits::Range(1e-4, 0.05));
    a->Visit("segment_points", &segment_points, "interior points checked per link segment", Limits::Range(0, kMaxSegmentPoints));
  }
};

/// Why a plan is infeasible or unsafe. Names for the wire: PlanIssueName.
enum class PlanIssue : int8_t {
  kNone = 0,
  kVelocityLimit = 1,      ///< infeasible: index = joint (0-based)
  kAccelerationLimit = 2,  ///< infeasible: index = joint (0-based)
  kJointLimit = 3,         ///< unsafe: index = joint (0-based)
  kArmOverTable = 4,       ///< unsafe: index = link 1..7
  kRacketOverTable = 5,    ///< unsafe: index = rim point 0..7, 8 = handle
};

/// Static string (no allocation), e.g. "joint_limit"; "" for kNone.
const char* PlanIssueName(PlanIssue issue);

struct PlanCheck {
  bool feasible = true;   ///< within velocity and acceleration limits
  bool safe = true;       ///< within joint limits, clear of the table
  PlanIssue reason = PlanIssue::kNone;
  int index = -1;         ///< joint, link or racket point (see PlanIssue); −1 with kNone
  double time = 0.0;      ///< [s] from the plan's start where the problem occurs
  double value = 0.0;     ///< offending value: |q̇| [rad/s], |q̈| [rad/s²], q [rad] or z [m]
};

/// Checks `plan` (see the header comment). The WAM's mount and racket tool come from `wam`.
PlanCheck CheckPlan(const Quintic& plan, const models::WamConfig& wam, const models::TableConfig& table,
                    const models::RacketGeometry& racket, const PlanLimitsConfig& limits = {});

}  // namespace ttbot::planning
