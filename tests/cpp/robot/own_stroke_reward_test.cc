// The reward from the robot's own data (robot/own_stroke_reward.h): the racket by forward
// kinematics and its velocity J_v q̇ (against a finite difference of the kinematics), the ball
// carried by gravity from perception's last estimate, and which stroke a sample belongs to.
#include "robot/own_stroke_reward.h"

#include <gtest/gtest.h>

#include "models/wam_config.h"

namespace ttbot::robot {
namespace {

using Eigen::Vector3d;
using kinematics::JointVector;

struct Arm {
  models::WamConfig wam;
  kinematics::WamFrames Frames(const JointVector& q) const {
    kinematics::WamFrames f;
    kinematics::WamForwardKinematics(q, wam.base(), wam.tool(), &f);
    return f;
  }
};

TEST(OwnStrokeRewardTest, RacketByKinematicsAndBallByGravityGiveThePapersReward) {
  const prediction::StrikingRewardConfig config;
  const double g = 9.81;
  OwnStrokeReward own(config, g);
  prediction::StrikingReward reference(config);
  Arm arm;
  JointVector qd;
  qd << 1.5, -2.0, 0.5, 2.5, -1.0, 0.8, 0.3;
  const kinematics::WamFrames f0 = arm.Frames(arm.wam.awaiting());
  if ((kinematics::WamToolJacobian(f0).topRows<3>() * qd).x() < 0.0) qd = -qd;  // towards the ball (+x)
  // Perception's estimate at t = 0.100: 5 cm from the racket, coming at it.
  const Vector3d p0 = f0.tool.translation() + Vector3d(0.05, 0.02, -0.01), v0(-5.0, 0.1, 0.4);
  own.OnBall(0.100, 7, p0, v0);
  own.OnPlan(7, 0.110);
  int counted = 0;
  for (int k = 0; k < 10; ++k) {
    const double t = 0.100 + 0.002 * k, age = t - 0.100;
    const JointVector q = arm.wam.awaiting() + qd * (t - 0.100);
    const kinematics::WamFrames f = arm.Frames(q);
    own.OnControl(t, f, qd);
    // Independent: the racket velocity by a central difference of the kinematics, the ball by hand.
    const double h = 1e-6;
    const Vector3d vr = (arm.Frames(q + h * qd).tool.translation() - arm.Frames(q - h * qd).tool.translation()) / (2 * h);
    const Vector3d pb = p0 + age * v0 + Vector3d(0, 0, -0.5 * g * age * age), vb = v0 + Vector3d(0, 0, -g * age);
    reference.AddSample(t, pb, vb, f.tool.translation(), vr);
    counted += prediction::StrikingReward::Counts(vb, vr);
  }
  ASSERT_GT(counted, 0);  // the test's motion moves the racket towards the ball
  const OwnStrokeRewardResult r = own.Result(7);
  const prediction::StrikingRewardValue want = reference.Evaluate(0.110);
  ASSERT_TRUE(r.valid);
  EXPECT_EQ(r.value.samples, want.samples);
  EXPECT_NEAR(r.value.reward_pos, want.reward_pos, 1e-7);
  EXPECT_NEAR(r.value.reward_vel, want.reward_vel, 1e-7);
  EXPECT_NEAR(r.value.reward, want.reward, 1e-7);
  EXPECT_EQ(r.value.t_h, 0.110);
}

TEST(OwnStrokeRewardTest, SamplesBelongToTheOpenStrokeAndItsFreshBall) {
  const prediction::StrikingRewardConfig config;
  OwnStrokeReward own(config, 9.81, 0.02);
  Arm arm;
  JointVector qd = JointVector::Zero();
  qd[1] = 2.0;  // joint 2 swings the racket
  const kinematics::WamFrames f = arm.Frames(arm.wam.awaiting());
  const Vector3d racket_vel = kinematics::WamToolJacobian(f).topRows<3>() * qd;
  const double sign = racket_vel.x() > 0 ? 1.0 : -1.0;
  qd *= sign;  // towards the ball (+x)
  const Vector3d at = f.tool.translation();

  EXPECT_FALSE(own.Result(1).valid);  // nothing planned yet
  own.OnBall(0.0, 1, at, Vector3d(-5, 0, 0));
  own.OnControl(0.001, f, qd);  // before any plan: not a stroke
  own.OnPlan(1, 0.01);
  own.OnControl(0.002, f, qd);  // counted
  own.OnControl(0.030, f, qd);  // the estimate is 30 ms old (> 20 ms): not counted
  own.OnBall(0.031, 0, at, Vector3d(-5, 0, 0));  // perception closed the incoming ball
  own.OnControl(0.032, f, qd);
  EXPECT_EQ(own.Result(1).value.samples, 1);
  // The racket on the ball, moving straight at it? f_p = 1 at 2 ms.
  EXPECT_GT(own.Result(1).value.reward_pos, 0.99);

  // The next flight's plan closes stroke 1, which is kept; stroke 2 starts empty.
  own.OnBall(1.0, 2, at, Vector3d(-5, 0, 0));
  own.OnPlan(2, 1.01);
  own.OnControl(1.002, f, qd);
  own.OnControl(1.004, f, qd);
  EXPECT_EQ(own.Result(1).value.samples, 1);
  EXPECT_EQ(own.Result(2).value.samples, 2);
  EXPECT_EQ(own.Result(2).value.t_h, 1.01);
  own.OnPlan(3, 2.0);
  EXPECT_FALSE(own.Result(1).valid);  // only the one before the open stroke is kept
  EXPECT_TRUE(own.Result(2).valid);
  EXPECT_FALSE(own.Result(0).valid);
}

TEST(OwnStrokeRewardTest, ABallSeenLeavingEndsTheIncomingBallAtTheClosestApproach) {
  // The racket stands at `at` moving +x; the estimated ball flies through it along −x, passing
  // closest at t = 0.010. Perception keeps the incoming estimate until it sees the ball leave at
  // t = 0.016 (the filter's lag): the samples after the closest approach are cut.
  const prediction::StrikingRewardConfig config;
  Arm arm;
  const kinematics::WamFrames f = arm.Frames(arm.wam.awaiting());
  JointVector qd = JointVector::Zero();
  qd[1] = 2.0;
  if ((kinematics::WamToolJacobian(f).topRows<3>() * qd).x() < 0.0) qd = -qd;
  const Vector3d at = f.tool.translation(), v(-5, 0, 0);
  auto run = [&](bool seen_leaving) {
    OwnStrokeReward own(config, 0.0);
    own.OnPlan(4, 0.010);
    for (int k = 0; k <= 10; ++k) {
      const double t = 0.002 * k;
      if (k % 2 == 0 && t < 0.015) own.OnBall(t, 4, at + Vector3d(0.0, 0.0, 0.01) + (t - 0.010) * v, v);
      if (k == 8 && seen_leaving) own.OnBall(0.016, 0, at, Vector3d(5, 0, 0));
      own.OnControl(t, f, qd);
    }
    return own.Result(4).value;
  };
  const prediction::StrikingRewardValue cut = run(true), full = run(false);
  EXPECT_EQ(full.samples, 11);  // t = 0 … 0.020 (the estimate of 0.012 serves to 0.032 at most)
  EXPECT_EQ(cut.samples, 6);   // t = 0 … 0.010
  EXPECT_NE(cut.reward_pos, full.reward_pos);
}

}  // namespace
}  // namespace ttbot::robot
