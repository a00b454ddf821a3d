// The MJCF scene compiles, carries the names other modules rely on, and its limits are the
// WamConfig's (which are PHYSICS.md's, written out again here as the independent reference).
#include "sim/world/scene_mjcf.h"

#include <gtest/gtest.h>

#include "models/mujoco_model.h"

namespace ttbot::sim {
namespace {

TEST(SceneMjcf, DefaultSceneLoadsWithNamedObjects) {
  const MujocoModel model(BuildDefaultSceneMjcf());
  const mjModel* m = model.model();
  EXPECT_EQ(m->nq, 7);
  EXPECT_EQ(m->nv, 7);
  EXPECT_EQ(m->nu, 7);
  EXPECT_EQ(m->nmocap, 2);
  for (const char* b : {"wam_base", "wam_link1", "wam_link2", "wam_link3", "wam_link4", "wam_link5", "wam_link6",
                        "wam_link7", "wam_flange", "racket", "ball", "opponent_racket", "table"})
    EXPECT_NO_THROW(model.BodyId(b)) << b;
  for (const char* s : {"racket_centre", "opponent_racket_centre", "ball_centre"}) EXPECT_NO_THROW(model.SiteId(s)) << s;
  const CameraRig rig;
  ASSERT_EQ(rig.ball_cameras.size(), 4u);
  ASSERT_EQ(rig.opponent_cameras.size(), 3u);
  EXPECT_EQ(m->ncam, 7);
  for (const auto& c : rig.ball_cameras) EXPECT_NO_THROW(model.CameraId(c.name)) << c.name;
  for (const auto& c : rig.opponent_cameras) EXPECT_NO_THROW(model.CameraId(c.name)) << c.name;
  EXPECT_THROW(model.BodyId("no_such_body"), std::out_of_range);
}

TEST(SceneMjcf, JointRangesAndTorqueLimitsArePhysicsMd) {
  const double lo[7] = {-2.6, -2.0, -2.8, -0.9, -4.76, -1.6, -3.0};
  const double hi[7] = {2.6, 2.0, 2.8, 3.1, 1.24, 1.6, 3.0};
  const double tau[7] = {60, 60, 45, 30, 10, 10, 10};
  const MujocoModel model(BuildDefaultSceneMjcf());
  const mjModel* m = model.model();
  for (int i = 0; i < 7; ++i) {
    const int j = model.JointId("j" + std::to_string(i + 1));
    EXPECT_EQ(j, i);
    EXPECT_TRUE(m->jnt_limited[j]);
    EXPECT_DOUBLE_EQ(m->jnt_range[2 * j], lo[i]);
    EXPECT_DOUBLE_EQ(m->jnt_range[2 * j + 1], hi[i]);
    const int a = model.ActuatorId("m" + std::to_string(i + 1));
    EXPECT_EQ(m->actuator_trnid[2 * a], j);
    EXPECT_TRUE(m->actuator_ctrllimited[a]);
    EXPECT_DOUBLE_EQ(m->actuator_ctrlrange[2 * a], -tau[i]);
    EXPECT_DOUBLE_EQ(m->actuator_ctrlrange[2 * a + 1], tau[i]);
    EXPECT_DOUBLE_EQ(m->actuator_gear[6 * a], 1.0);
  }
}

TEST(SceneMjcf, OptionsAreEulerWithoutContacts) {
  const MujocoModel model(BuildDefaultSceneMjcf(0.002));
  const mjModel* m = model.model();
  EXPECT_DOUBLE_EQ(m->opt.timestep, 0.002);
  EXPECT_EQ(m->opt.integrator, mjINT_EULER);
  EXPECT_TRUE(m->opt.disableflags & mjDSBL_CONTACT);
  EXPECT_DOUBLE_EQ(m->opt.gravity[2], -9.81);
}

TEST(SceneMjcf, BallIsMocapWithoutCollision) {
  const MujocoModel model(BuildDefaultSceneMjcf());
  const mjModel* m = model.model();
  const int b = model.BodyId("ball");
  EXPECT_GE(m->body_mocapid[b], 0);
  const int g = m->body_geomadr[b];
  EXPECT_EQ(m->geom_type[g], mjGEOM_SPHERE);
  EXPECT_DOUBLE_EQ(m->geom_size[3 * g], 0.02);
  EXPECT_EQ(m->geom_contype[g], 0);
  EXPECT_EQ(m->geom_conaffinity[g], 0);
}

TEST(SceneMjcf, BadXmlThrowsWithMujocoMessage) {
  try {
    MujocoModel bad("<mujoco><worldbody><body><geom type=\"sphere\"/></bod></worldbody></mujoco>");
    FAIL() << "expected MujocoLoadError";
  } catch (const models::MujocoLoadError& e) {
    EXPECT_NE(std::string(e.what()).find("scene.xml"), std::string::npos) << e.what();
  }
}

TEST(SceneMjcf, AwaitingPoseOutsideLimitsIsRejected) {
  WamConfig wam;
  wam.awaiting_q[3] = 3.5;
  EXPECT_THROW(BuildSceneMjcf(TableConfig{}, RacketGeometry{}, wam, CameraRig{}), std::invalid_argument);
}

}  // namespace
}  // namespace ttbot::sim
