// The inverse-dynamics controller on the full scene: it holds the awaiting pose under gravity,
// respects the motor limits on a step it cannot follow, and its feed-forward reproduces the
// desired acceleration through MuJoCo's Euler step (which treats damping implicitly).
#include "control/inverse_dynamics_controller.h"

#include <gtest/gtest.h>

#include "support/allocation_counter.h"

#include <atomic>
#include <cstdio>
#include <cstdlib>
#include <new>
#include <random>

#include "planning/quintic.h"
#include "planning/stroke_sequencer.h"
#include "sim/world/scene_mjcf.h"


namespace ttbot::control {
namespace {

using models::MujocoModel;

constexpr int kStepsPerTick = 2;  // 1 kHz physics, 500 Hz control

struct Rig {
  MujocoModel model{sim::BuildDefaultSceneMjcf(0.001)};
  models::MujocoData data = model.MakeData();
  models::WamConfig wam;

  JointVector q() const { return JointVector(data->qpos); }
  JointVector qd() const { return JointVector(data->qvel); }
  void Set(const JointVector& q, const JointVector& qd) {
    for (int i = 0; i < 7; ++i) data->qpos[i] = q[i], data->qvel[i] = qd[i];
    mj_forward(model.model(), data.get());
  }
};

// Coulomb friction alone could hold a pose still, so the hold is also run without it.
TEST(InverseDynamicsController, HoldsAwaitingPoseUnderGravity) {
  for (const bool with_friction : {true, false}) {
    Rig rig;
    if (!with_friction)
      for (int i = 0; i < 7; ++i) rig.model.mutable_model()->dof_frictionloss[i] = 0.0;
    InverseDynamicsController c(rig.model, ControllerConfig{});
    const JointVector q_des = rig.wam.awaiting(), zero = JointVector::Zero();
    rig.Set(q_des, zero);
    double max_err = 0.0, max_ratio = 0.0;
    for (int tick = 0; tick < 2500; ++tick) {  // 5 s
      const ControllerOutput& out = c.Compute(rig.q(), rig.qd(), q_des, zero, zero);
      for (int i = 0; i < 7; ++i) {
        rig.data->ctrl[i] = out.torque[i];
        max_ratio = std::max(max_ratio, std::abs(out.torque[i]) / c.torque_limit()[i]);
      }
      for (int s = 0; s < kStepsPerTick; ++s) {
        mj_step(rig.model.model(), rig.data.get());
        max_err = std::max(max_err, (rig.q() - q_des).cwiseAbs().maxCoeff());
      }
    }
    std::printf("hold awaiting pose 5 s (%s friction): max |q - q_des| = %.3g rad, max |tau|/tau_max = %.3f\n",
                with_friction ? "with" : "without", max_err, max_ratio);
    EXPECT_LE(max_err, 1e-2);
    EXPECT_LE(max_err, 1e-6) << "a perfect-model computed-torque loop should hold far better than 1e-2";
    EXPECT_LE(max_ratio, 1.0);
  }
}

TEST(InverseDynamicsController, StepCommandSaturatesButNeverExceedsLimits) {
  Rig rig;
  InverseDynamicsController c(rig.model, ControllerConfig{});
  const JointVector q0 = rig.wam.awaiting(), zero = JointVector::Zero();
  JointVector q_des = q0;
  q_des[0] -= 1.0;  // 1 rad on joint 1, stays inside its limits
  rig.Set(q0, zero);
  int saturated_ticks = 0;
  double worst = 0.0;
  for (int tick = 0; tick < 1500; ++tick) {  // 3 s
    const ControllerOutput& out = c.Compute(rig.q(), rig.qd(), q_des, zero, zero);
    for (int i = 0; i < 7; ++i) {
      ASSERT_LE(std::abs(out.torque[i]), c.torque_limit()[i]) << "tick " << tick << " joint " << i;
      ASSERT_EQ(out.saturated[i], std::abs(out.torque_unsaturated[i]) > c.torque_limit()[i]);
      rig.data->ctrl[i] = out.torque[i];
    }
    saturated_ticks += out.saturated[0];
    for (int s = 0; s < kStepsPerTick; ++s) {
      mj_step(rig.model.model(), rig.data.get());
      for (int i = 0; i < 7; ++i) worst = std::max(worst, std::abs(rig.data->actuator_force[i]) / c.torque_limit()[i]);
    }
  }
  const double final_err = (rig.q() - q_des).cwiseAbs().maxCoeff();
  std::printf("1 rad step on J1: %d saturated ticks on J1, max |tau|/tau_max = %.3f, error after 3 s = %.3g rad\n",
              saturated_ticks, worst, final_err);
  EXPECT_GT(saturated_ticks, 5);
  EXPECT_LE(worst, 1.0);
  EXPECT_LE(final_err, 1e-3);
}

// The controller follows a feasible quintic (issue 3: within 1e-2 rad): the awaiting pose to the
// forehand preparation pose, then a hitting-like move that ends at speed. The plant is the full
// scene with Coulomb friction, the controller's model the same arm: the PD must absorb the
// zero-order hold between the 2 ms tick and the two 1 ms physics steps.
TEST(InverseDynamicsController, TracksFeasibleQuintic) {
  Rig rig;
  InverseDynamicsController c(rig.model, ControllerConfig{});
  const planning::SequencerConfig seq;
  planning::JointState a, prep, hit;
  a.q = rig.wam.awaiting();
  prep.q = JointVector(seq.preparation_q[0].data());
  hit.q = prep.q + (JointVector() << 0.3, 0.4, -0.2, -0.5, 0.3, 0.2, -0.3).finished();
  hit.qd << 1.5, 2.0, -1.0, -2.5, 1.5, 1.0, -1.5;
  const planning::Quintic moves[] = {planning::Quintic(a, prep, 0.4), planning::Quintic(prep, hit, 0.35)};
  rig.Set(a.q, JointVector::Zero());
  double max_err = 0.0, max_ratio = 0.0;
  for (const planning::Quintic& m : moves) {
    const planning::QuinticPeaks pk = m.Peaks();
    for (int j = 0; j < 7; ++j) {  // feasible: within the planners' limits
      ASSERT_LE(pk.velocity[j], rig.wam.velocity_limit[j]);
      ASSERT_LE(pk.acceleration[j], rig.wam.acceleration_limit[j]);
    }
    const int ticks = static_cast<int>(std::lround(m.duration() / 0.002));
    for (int tick = 0; tick <= ticks; ++tick) {
      const planning::JointState d = m.At(tick * 0.002);
      max_err = std::max(max_err, (rig.q() - d.q).cwiseAbs().maxCoeff());
      if (tick == ticks) break;
      const ControllerOutput& out = c.Compute(rig.q(), rig.qd(), d.q, d.qd, d.qdd);
      for (int i = 0; i < 7; ++i) {
        rig.data->ctrl[i] = out.torque[i];
        max_ratio = std::max(max_ratio, std::abs(out.torque[i]) / c.torque_limit()[i]);
      }
      for (int s = 0; s < kStepsPerTick; ++s) mj_step(rig.model.model(), rig.data.get());
    }
  }
  std::printf("feasible quintics: max tracking error %.3g rad, max |tau|/tau_max %.3f\n", max_err, max_ratio);
  EXPECT_LE(max_err, 1e-2);
  EXPECT_LT(max_ratio, 1.0);  // feasible and unsaturated, so the tracking is the controller's
}

// ID with no PD, applied for one Euler step, must give back q̈_des. A plain mj_inverse of q̈_des
// (no handling of the implicit damping) must not: that is what makes the test able to fail.
// With Coulomb friction the controller goes through mj_inverse (constraint rows exist); without,
// through its M a + bias − passive shortcut: both paths are checked.
class FeedForward : public ::testing::TestWithParam<bool> {};
TEST_P(FeedForward, ReproducesDesiredAcceleration) {
  Rig rig;
  if (GetParam())
    for (int i = 0; i < 7; ++i) rig.model.mutable_model()->dof_frictionloss[i] = 0.0;
  ControllerConfig no_pd;
  no_pd.kp.fill(0.0);
  no_pd.kd.fill(0.0);
  InverseDynamicsController c(rig.model, no_pd);
  const mjModel* m = rig.model.model();
  const double h = m->opt.timestep;
  std::mt19937 gen(7);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  double worst = 0.0, worst_without_damping_term = 0.0;
  int tested = 0;
  for (int trial = 0; trial < 200; ++trial) {
    JointVector q, qd, qdd;
    for (int i = 0; i < 7; ++i) {
      const double mid = 0.5 * (rig.wam.joint_lower[i] + rig.wam.joint_upper[i]);
      const double half = 0.5 * (rig.wam.joint_upper[i] - rig.wam.joint_lower[i]) - 0.2;
      q[i] = mid + half * u(gen);
      qd[i] = 3.0 * u(gen);
      qdd[i] = 30.0 * u(gen);
    }
    const ControllerOutput& out = c.Compute(q, qd, q, qd, qdd);
    if (out.any_saturated) continue;
    ++tested;
    const JointVector tau = out.torque;
    rig.Set(q, qd);
    for (int i = 0; i < 7; ++i) rig.data->qacc[i] = qdd[i];
    mj_inverse(m, rig.data.get());
    const JointVector tau_plain(rig.data->qfrc_inverse);
    for (int variant = 0; variant < 2; ++variant) {
      rig.Set(q, qd);
      for (int i = 0; i < 7; ++i) rig.data->ctrl[i] = variant ? tau_plain[i] : tau[i];
      mj_step(m, rig.data.get());
      const double err = ((rig.qd() - qd) / h - qdd).cwiseAbs().maxCoeff();
      (variant ? worst_without_damping_term : worst) = std::max(variant ? worst_without_damping_term : worst, err);
    }
  }
  std::printf("feed-forward (%s) over %d states: max |qdd - qdd_des| = %.3g rad/s^2 (plain mj_inverse: %.3g)\n",
              GetParam() ? "no Coulomb friction" : "with Coulomb friction", tested, worst, worst_without_damping_term);
  ASSERT_GT(tested, 100);
  EXPECT_LE(worst, 1e-6);
  EXPECT_GT(worst_without_damping_term, 1e-3);
}
INSTANTIATE_TEST_SUITE_P(InverseDynamicsController, FeedForward, ::testing::Values(false, true),
                         [](const auto& info) { return info.param ? "Frictionless" : "WithCoulombFriction"; });

TEST(InverseDynamicsController, LinkMassesAreBarrettSpec) {
  const double spec[7] = {10.768, 3.8749, 1.8023, 2.4007, 0.12376, 0.41797, 0.068648};  // PHYSICS.md
  Rig rig;
  for (int i = 0; i < 7; ++i)
    EXPECT_DOUBLE_EQ(rig.model.model()->body_mass[rig.model.BodyId("wam_link" + std::to_string(i + 1))], spec[i]);
}

// Compute()'s cost is measured by `ttbot-bench`; here only that it never allocates.
TEST(InverseDynamicsController, ComputeIsAllocationFree) {
  Rig rig;
  InverseDynamicsController c(rig.model, ControllerConfig{});
  const JointVector q = rig.wam.awaiting(), qd = JointVector::Constant(0.5), a = JointVector::Constant(1.0);
  c.Compute(q, qd, q, qd, a);
  constexpr int kCalls = 2000;
  const long before = ttbot::test_support::Allocations();
  double sink = 0.0;
  for (int k = 0; k < kCalls; ++k) sink += c.Compute(q, qd, q, qd, a).torque[0];
  const long allocations = ttbot::test_support::Allocations() - before;
  EXPECT_EQ(allocations, 0) << "sink " << sink;
}

TEST(InverseDynamicsController, RejectsAModelThatIsNotTheWam) {
  const MujocoModel pendulum(
      "<mujoco><worldbody><body><joint type=\"hinge\"/><inertial pos=\"0 0 0\" mass=\"1\" diaginertia=\"1 1 1\"/>"
      "</body></worldbody></mujoco>");
  EXPECT_THROW(InverseDynamicsController(pendulum, ControllerConfig{}), std::invalid_argument);
}

}  // namespace
}  // namespace ttbot::control
