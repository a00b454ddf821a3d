// The safety supervisor: each check trips exactly past its limit (and not inside it), and, in a
// closed loop on the MuJoCo scene with the inverse-dynamics controller, every injected fault stops
// a moving arm within 0.3 s without a command above the torque limits, holds it, and refuses to
// reset while the arm moves.
#include "control/safety_supervisor.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <limits>
#include <functional>
#include <memory>
#include <random>
#include <vector>

#include "control/inverse_dynamics_controller.h"
#include "kinematics/table_clearance.h"
#include "planning/quintic.h"
#include "planning/stroke_sequencer.h"
#include "sim/world/scene_mjcf.h"
#include "support/allocation_counter.h"

namespace ttbot::control {
namespace {

constexpr double kPeriod = 0.002;
const models::WamConfig kWam;
const models::TableConfig kTable;
const models::RacketGeometry kRacket;

struct Inputs {
  JointVector q = kWam.awaiting(), qd = JointVector::Zero(), q_des = kWam.awaiting(), qd_des = JointVector::Zero(),
              qdd_des = JointVector::Zero(), torque = JointVector::Zero();
  bool stroke = false;
  double ball_age = 0.0;
  SafetyTick Tick(double t) const {
    SafetyTick k;
    k.t = t;
    k.q = &q, k.qd = &qd, k.q_des = &q_des, k.qd_des = &qd_des, k.qdd_des = &qdd_des, k.torque = &torque;
    k.stroke_running = stroke;
    k.ball_age = ball_age;
    return k;
  }
};

SafetySupervisor Make(SafetyConfig c = {}) { return SafetySupervisor(c, kWam, kTable, kRacket, kPeriod); }

TEST(SafetySupervisor, QuietAtTheAwaitingPose) {
  SafetySupervisor s = Make();
  Inputs in;
  for (int k = 0; k < 100; ++k) EXPECT_FALSE(s.Check(in.Tick(k * kPeriod)));
  EXPECT_EQ(s.faults(), 0);
}

// Each limit: a value just inside passes, just past it trips with the right fault and index.
TEST(SafetySupervisor, EachLimitTripsJustPastIt) {
  const SafetyConfig c;
  struct Case {
    const char* what;
    SafetyFault fault;
    int index;
    std::function<void(Inputs*, double)> set;  // eps > 0: past the limit, < 0: inside
  };
  const std::vector<Case> cases = {
      {"upper joint 0", SafetyFault::kJointPosition, 0,
       [&](Inputs* in, double e) { in->q[0] = kWam.joint_upper[0] + c.position_tolerance + e; }},
      {"lower joint 4", SafetyFault::kJointPosition, 4,
       [&](Inputs* in, double e) { in->q[4] = kWam.joint_lower[4] - c.position_tolerance - e; }},
      {"velocity joint 5", SafetyFault::kJointVelocity, 5,
       [&](Inputs* in, double e) { in->qd[5] = -(c.velocity_factor * kWam.velocity_limit[5] + e); }},
      {"torque joint 2", SafetyFault::kTorque, 2,
       [&](Inputs* in, double e) { in->torque[2] = kWam.torque_limit[2] * (1 + c.torque_tolerance) + e; }},
      {"ball age in a stroke", SafetyFault::kStaleBall, -1,
       [&](Inputs* in, double e) { in->stroke = true, in->ball_age = c.ball_stale_s + e; }},
  };
  for (const Case& k : cases) {
    for (const double eps : {-1e-6, 1e-6}) {
      SafetySupervisor s = Make();
      Inputs in;
      k.set(&in, eps);
      const bool tripped = s.Check(in.Tick(0.0));
      EXPECT_EQ(tripped, eps > 0) << k.what << " eps " << eps;
      if (eps > 0) {
        EXPECT_EQ(s.fault().fault, k.fault) << k.what;
        EXPECT_EQ(s.fault().index, k.index) << k.what;
      }
    }
  }
  // A stale ball outside a stroke is no fault (between strokes nothing is tracked).
  SafetySupervisor s = Make();
  Inputs in;
  in.ball_age = 100.0;
  EXPECT_FALSE(s.Check(in.Tick(0.0)));
}

TEST(SafetySupervisor, NonFiniteAnywhereTrips) {
  for (int which = 0; which < 6; ++which)
    for (const double bad : {std::numeric_limits<double>::quiet_NaN(), std::numeric_limits<double>::infinity()}) {
      SafetySupervisor s = Make();
      Inputs in;
      JointVector* v[] = {&in.q, &in.qd, &in.q_des, &in.qd_des, &in.qdd_des, &in.torque};
      (*v[which])[3] = bad;
      ASSERT_TRUE(s.Check(in.Tick(0.0))) << which;
      EXPECT_EQ(s.fault().fault, SafetyFault::kNonFinite);
      EXPECT_EQ(s.fault().index, 3);
    }
}

TEST(SafetySupervisor, OverrunOfNPeriods) {
  const SafetyConfig c;
  for (const double late : {c.overrun_periods - 0.5, c.overrun_periods + 0.5}) {
    SafetySupervisor s = Make();
    Inputs in;
    ASSERT_FALSE(s.Check(in.Tick(0.0)));
    ASSERT_FALSE(s.Check(in.Tick(kPeriod)));
    const bool tripped = s.Check(in.Tick(kPeriod + late * kPeriod));
    EXPECT_EQ(tripped, late > c.overrun_periods);
    if (tripped) EXPECT_EQ(s.fault().fault, SafetyFault::kLoopOverrun);
  }
}

// A configuration with the racket on the table: found by the same clearance geometry, then the
// supervisor must name the racket (or the arm) and the point.
TEST(SafetySupervisor, RacketOverTheTable) {
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> u(0, 1);
  kinematics::WamFrames f;
  const kinematics::TableClearance none{0.03, 0.0, 0.0, 3};
  int found = 0;
  for (int trial = 0; trial < 20000 && found < 5; ++trial) {
    JointVector q;
    for (int j = 0; j < 7; ++j) q[j] = kWam.joint_lower[j] + u(rng) * (kWam.joint_upper[j] - kWam.joint_lower[j]);
    kinematics::WamForwardKinematics(q, kWam.base(), kWam.tool(), &f);
    const kinematics::ClearanceViolation v = kinematics::CheckTableClearance(f, kTable, kRacket, none);
    if (!v) continue;
    ++found;
    SafetySupervisor s = Make();
    Inputs in;
    in.q = q;
    ASSERT_TRUE(s.Check(in.Tick(0.0)));
    EXPECT_EQ(s.fault().fault,
              v.part == kinematics::ClearanceViolation::Part::kArm ? SafetyFault::kArmOverTable : SafetyFault::kRacketOverTable);
    EXPECT_EQ(s.fault().index, v.index);
    EXPECT_LE(s.fault().value, kTable.height + 0.03 + kRacket.radius);
  }
  EXPECT_EQ(found, 5);
}

TEST(SafetySupervisor, DisabledNeverTrips) {
  SafetyConfig c;
  c.enabled = false;
  SafetySupervisor s = Make(c);
  Inputs in;
  in.qd[0] = 1e3;
  EXPECT_FALSE(s.Check(in.Tick(0.0)));
}

// --- closed loop --------------------------------------------------------------------------

constexpr int kStepsPerTick = 2;  // 1 kHz physics, 500 Hz control

struct Arm {
  models::MujocoModel model{sim::BuildDefaultSceneMjcf(0.001)};
  models::MujocoData data = model.MakeData();
  JointVector q() const { return JointVector(data->qpos); }
  JointVector qd() const { return JointVector(data->qvel); }
};

// A pose near the awaiting one whose racket (not the arm) is inside the table's keep-out volume.
JointVector RacketOnTablePose() {
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  kinematics::WamFrames f;
  const kinematics::TableClearance c{0.03, 0.0, 0.0, 3};
  for (int trial = 0; trial < 200000; ++trial) {
    JointVector q = kWam.awaiting();
    for (int j = 0; j < 7; ++j) q[j] += 1.5 * u(rng);
    bool inside = true;
    for (int j = 0; j < 7; ++j) inside = inside && q[j] > kWam.joint_lower[j] + 0.1 && q[j] < kWam.joint_upper[j] - 0.1;
    if (!inside) continue;
    kinematics::WamForwardKinematics(q, kWam.base(), kWam.tool(), &f);
    const kinematics::ClearanceViolation v = kinematics::CheckTableClearance(f, kTable, kRacket, c);
    // The racket well below the surface, and no arm point in the volume.
    if (v.part == kinematics::ClearanceViolation::Part::kRacket && v.z < kTable.height - 0.05) return q;
  }
  ADD_FAILURE() << "no pose with the racket on the table near the awaiting pose";
  return kWam.awaiting();
}

// What a fault does to the loop at tick `at` (and after): returns the inputs' changes.
struct Injection {
  const char* name;
  SafetyFault expected;
  // Before the controller: may change the reference or the measurement the loop sees; may set
  // an external torque on the plant; may skip ticks (returns the extra time).
  std::function<double(int tick, Inputs* in, Arm* arm)> inject;
};

struct StopResult {
  bool tripped = false;
  SafetyFault fault = SafetyFault::kNone;
  double trip_t = 0, rest_t = -1, max_torque_ratio = 0;
  bool reset_while_moving = true;
};

// A fast movement (awaiting -> forehand preparation pose and on, as a stroke), the fault injected
// 0.2 s in, while the arm is at speed.
StopResult RunWithFault(const Injection& inj) {
  Arm arm;
  ControllerConfig cc;
  InverseDynamicsController ctl(arm.model, cc);
  SafetySupervisor sup = Make();
  const planning::SequencerConfig seq;
  planning::JointState a, prep;
  a.q = kWam.awaiting();
  prep.q = JointVector(seq.preparation_q[0].data());
  prep.qd << 2.0, 2.0, -1.5, -2.5, 3.0, 2.0, -2.0;
  const planning::Quintic move(a, prep, 0.4);
  for (int i = 0; i < 7; ++i) arm.data->qpos[i] = a.q[i];
  mj_forward(arm.model.model(), arm.data.get());
  StopResult r;
  double t = 0.0;
  const int inject_at = 100;  // 0.2 s
  for (int tick = 0; tick < 1000; ++tick) {
    Inputs in;
    in.q = arm.q();
    in.qd = arm.qd();
    const planning::JointState d = move.At(std::min(t, move.duration()));
    in.q_des = d.q, in.qd_des = d.qd, in.qdd_des = d.qdd;
    in.stroke = t < move.duration();
    in.ball_age = 0.0;
    for (int i = 0; i < 7; ++i) arm.data->qfrc_applied[i] = 0.0;
    if (tick >= inject_at) t += inj.inject(tick - inject_at, &in, &arm);
    const bool was = sup.faulted();
    if (was) sup.StopReference(in.q, in.qd, &in.q_des, &in.qd_des, &in.qdd_des);
    const JointVector qc = in.q.allFinite() ? in.q : sup.last_finite_q();
    const JointVector qdc = in.qd.allFinite() ? in.qd : sup.last_finite_qd();
    ControllerOutput out = ctl.Compute(qc, qdc, in.q_des, in.qd_des, in.qdd_des);
    if (!was && inj.expected == SafetyFault::kTorque && tick >= inject_at) out.torque[1] = 2.5 * kWam.torque_limit[1];  // a bypassed clamp
    in.torque = out.torque;
    if (sup.Check(in.Tick(t)) && !was) {
      r.tripped = true;
      r.fault = sup.fault().fault;
      r.trip_t = t;
      sup.StopReference(in.q, in.qd, &in.q_des, &in.qd_des, &in.qdd_des);
      out = ctl.Compute(sup.last_finite_q(), sup.last_finite_qd(), in.q_des, in.qd_des, in.qdd_des);
      // The reset is refused while the arm still moves.
      r.reset_while_moving = sup.Reset(t);
    }
    JointVector cmd = out.torque;
    if (!cmd.allFinite()) cmd.setZero();
    for (int i = 0; i < 7; ++i) {
      arm.data->ctrl[i] = cmd[i];
      if (sup.faulted()) r.max_torque_ratio = std::max(r.max_torque_ratio, std::abs(cmd[i]) / kWam.torque_limit[i]);
    }
    for (int s = 0; s < kStepsPerTick; ++s) mj_step(arm.model.model(), arm.data.get());
    t += kPeriod;
    if (r.tripped && r.rest_t < 0 && (arm.qd().array().abs() < sup.config().rest_speed).all()) r.rest_t = t - r.trip_t;
  }
  return r;
}

TEST(SafetySupervisor, EveryInjectedFaultStopsTheArmWithinLimits) {
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const std::vector<Injection> injections = {
      {"reference past joint 0's limit", SafetyFault::kJointPosition,
       [](int, Inputs* in, Arm*) {
         in->q_des[0] = kWam.joint_upper[0] + 0.5, in->qd_des.setZero(), in->qdd_des.setZero();
         return 0.0;
       }},
      {"a push on the wrist (joint 5)", SafetyFault::kJointVelocity,
       [](int k, Inputs*, Arm* arm) {
         if (k < 15) arm->data->qfrc_applied[4] = 40.0;  // 40 N m for 30 ms
         return 0.0;
       }},
      {"a command past the torque limit", SafetyFault::kTorque, [](int, Inputs*, Arm*) { return 0.0; }},
      {"the racket driven into the table", SafetyFault::kRacketOverTable,
       [start = std::make_shared<JointVector>()](int k, Inputs* in, Arm* arm) {
         // From where the arm is, a 0.3 s ramp to a pose with the racket below the surface.
         static const JointVector bad = RacketOnTablePose();
         if (k == 0) *start = arm->q();
         const double s = std::min(1.0, k / 150.0);
         in->q_des = (1 - s) * *start + s * bad;
         in->qd_des.setZero(), in->qdd_des.setZero();
         return 0.0;
       }},
      {"the loop stalls for 10 periods", SafetyFault::kLoopOverrun,
       [](int k, Inputs*, Arm*) { return k == 0 ? 10 * kPeriod : 0.0; }},
      {"the ball state goes stale in the stroke", SafetyFault::kStaleBall,
       [](int k, Inputs* in, Arm*) {
         in->stroke = true;
         in->ball_age = 0.005 * k;
         return 0.0;
       }},
      {"NaN in the reference", SafetyFault::kNonFinite,
       [nan](int k, Inputs* in, Arm*) {
         if (k == 0) in->q_des[2] = nan;
         return 0.0;
       }},
      {"NaN in the measurement", SafetyFault::kNonFinite,
       [nan](int k, Inputs* in, Arm*) {
         if (k < 3) in->qd[6] = nan;
         return 0.0;
       }},
  };
  for (const Injection& inj : injections) {
    const StopResult r = RunWithFault(inj);
    std::printf("%-42s fault %-18s after %.3f s, at rest %.3f s later, max |tau|/limit while stopping %.3f\n", inj.name,
                SafetyFaultName(r.fault), r.trip_t - 0.2, r.rest_t, r.max_torque_ratio);
    ASSERT_TRUE(r.tripped) << inj.name;
    EXPECT_EQ(r.fault, inj.expected) << inj.name;
    EXPECT_GE(r.rest_t, 0.0) << inj.name << ": never at rest";
    EXPECT_LE(r.rest_t, 0.3) << inj.name;
    EXPECT_LE(r.max_torque_ratio, 1.0) << inj.name;
    EXPECT_FALSE(r.reset_while_moving) << inj.name << ": a reset while the arm moves must be refused";
  }
}

TEST(SafetySupervisor, HoldsAfterRestAndResetsThen) {
  SafetySupervisor s = Make();
  Inputs in;
  in.qd[0] = 1e3;
  ASSERT_TRUE(s.Check(in.Tick(0.0)));
  JointVector q_des, qd_des, qdd_des;
  s.StopReference(in.q, in.qd, &q_des, &qd_des, &qdd_des);
  EXPECT_FALSE(s.at_rest());
  EXPECT_FALSE(s.Reset(0.01));
  in.qd.setZero();
  const JointVector rest_q = in.q;
  s.StopReference(in.q, in.qd, &q_des, &qd_des, &qdd_des);
  EXPECT_TRUE(s.at_rest());
  in.q[1] += 0.01;  // drifts: the hold stays where it came to rest
  s.StopReference(in.q, in.qd, &q_des, &qd_des, &qdd_des);
  EXPECT_EQ(q_des, rest_q);
  EXPECT_TRUE(qd_des.isZero() && qdd_des.isZero());
  EXPECT_TRUE(s.Reset(0.02));
  EXPECT_FALSE(s.faulted());
  EXPECT_FALSE(s.Check(Inputs{}.Tick(0.022)));  // the reset is not an overrun
  EXPECT_EQ(s.faults(), 1);
}

TEST(SafetySupervisor, CheckAllocatesNothing) {
  SafetySupervisor s = Make();
  Inputs in;
  JointVector a, b, c;
  const long before = test_support::Allocations();
  for (int k = 0; k < 200; ++k) s.Check(in.Tick(k * kPeriod));
  in.qd[0] = 1e3;
  s.Check(in.Tick(1.0));
  s.StopReference(in.q, in.qd, &a, &b, &c);
  EXPECT_EQ(test_support::Allocations() - before, 0);
}

}  // namespace
}  // namespace ttbot::control

namespace ttbot::control {
namespace {

// A push can leave a joint at rest past its limit: after the reset it may move back, not further.
TEST(SafetySupervisor, AfterAResetAJointPastItsLimitMayOnlyMoveBack) {
  SafetySupervisor s = Make();
  Inputs in;
  in.q[4] = kWam.joint_upper[4] + 0.2;  // rested there
  ASSERT_TRUE(s.Check(in.Tick(0.0)));
  JointVector a, b, c;
  s.StopReference(in.q, in.qd, &a, &b, &c);
  ASSERT_TRUE(s.Reset(0.002));
  EXPECT_FALSE(s.Check(in.Tick(0.004))) << "where it rested";
  in.q[4] -= 0.1;  // back towards its range
  EXPECT_FALSE(s.Check(in.Tick(0.006)));
  in.q[4] += 0.05;  // out again, but not past where it rested
  EXPECT_FALSE(s.Check(in.Tick(0.008)));
  in.q[4] = kWam.joint_upper[4] - 0.1;  // inside: the normal bound is back
  EXPECT_FALSE(s.Check(in.Tick(0.010)));
  in.q[4] = kWam.joint_upper[4] + 0.1;
  EXPECT_TRUE(s.Check(in.Tick(0.012)));
  EXPECT_EQ(s.fault().fault, SafetyFault::kJointPosition);
}

TEST(SafetySupervisor, AfterAResetOnTheTableTheKeepOutWaitsUntilLeft) {
  SafetySupervisor s = Make();
  Inputs in;
  in.q = RacketOnTablePose();
  ASSERT_TRUE(s.Check(in.Tick(0.0)));
  JointVector a, b, c;
  s.StopReference(in.q, in.qd, &a, &b, &c);
  ASSERT_TRUE(s.Reset(0.002));
  EXPECT_FALSE(s.Check(in.Tick(0.004)));
  in.q = kWam.awaiting();  // left it
  EXPECT_FALSE(s.Check(in.Tick(0.006)));
  in.q = RacketOnTablePose();  // back in: a fault again
  EXPECT_TRUE(s.Check(in.Tick(0.008)));
}

}  // namespace
}  // namespace ttbot::control
