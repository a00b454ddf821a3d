// models::MujocoModel: a model built again from the same MJCF comes from the process's compiled
// copy (mj_copyModel) and must be the same model, bit for bit, yet independent of the first.
#include <gtest/gtest.h>

#include <cstring>

#include "models/mujoco_model.h"

namespace ttbot::models {
namespace {

constexpr const char* kPendulum = R"(<mujoco><option timestep="0.001"/><worldbody>
  <body name="link" pos="0 0 1"><joint name="hinge" type="hinge" axis="0 1 0"/>
  <geom type="capsule" fromto="0 0 0 0.3 0 0" size="0.02" mass="1"/></body></worldbody>
  <actuator><motor joint="hinge" name="motor"/></actuator></mujoco>)";

std::vector<double> Swing(const MujocoModel& m) {
  MujocoData d = m.MakeData();
  d->qpos[0] = 0.3;
  std::vector<double> out;
  for (int k = 0; k < 500; ++k) {
    d->ctrl[0] = 0.2 * std::sin(0.01 * k);
    mj_step(m.model(), d.get());
    out.push_back(d->qpos[0]);
  }
  return out;
}

TEST(MujocoModel, ABuildFromTheSameMjcfIsTheSameModelBitForBitAndIndependent) {
  MujocoModel first(kPendulum, "pendulum.xml");
  MujocoModel second(kPendulum, "pendulum.xml");
  ASSERT_NE(first.model(), second.model());
  EXPECT_EQ(first.model()->nbody, second.model()->nbody);
  EXPECT_EQ(std::memcmp(first.model()->body_mass, second.model()->body_mass, sizeof(mjtNum) * first.model()->nbody), 0);
  EXPECT_EQ(Swing(first), Swing(second));  // the same trajectory, to the last bit
  // Changing one (tools do: the timestep) leaves the other and later builds alone.
  second.mutable_model()->opt.timestep = 0.004;
  MujocoModel third(kPendulum, "pendulum.xml");
  EXPECT_EQ(first.model()->opt.timestep, 0.001);
  EXPECT_EQ(third.model()->opt.timestep, 0.001);
  EXPECT_NE(Swing(second), Swing(third));
  EXPECT_EQ(Swing(first), Swing(third));
  EXPECT_EQ(third.JointId("hinge"), 0);
}

TEST(MujocoModel, OtherMjcfIsCompiledAfreshAndBadMjcfStillFailsWithMuJoCosMessage) {
  std::string longer = kPendulum;
  longer.replace(longer.find("0.3 0 0"), 7, "0.6 0 0");
  MujocoModel a(kPendulum, "pendulum.xml"), b(longer, "pendulum.xml");
  EXPECT_NE(Swing(a), Swing(b));
  EXPECT_THROW(MujocoModel("<mujoco><worldbody><body></mujoco>", "bad.xml"), MujocoLoadError);
  EXPECT_THROW(MujocoModel("<mujoco><worldbody><body></mujoco>", "bad.xml"), MujocoLoadError);  // not cached
}

}  // namespace
}  // namespace ttbot::models
