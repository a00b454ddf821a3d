// The robot's flight id (robot/incoming_ball.h): which perceived events open and close an
// incoming ball, on scripted sequences of racket frames and ball states.
#include "robot/incoming_ball.h"

#include <gtest/gtest.h>

#include <cmath>

namespace ttbot::robot {
namespace {

const Eigen::Vector3d kIncomingPos(1.0, 0.0, 1.0), kIncomingVel(-6.0, 0.0, 0.5);

IncomingBall Make() { return IncomingBall(perception::SwingDetectorConfig{}, /*past_x=*/-1.9); }

// The racket rests, then swings: returns the time of the first fast frame.
double Swing(IncomingBall* b, double t0) {
  for (int k = 0; k < 5; ++k) b->OnRacketFrame(t0 + k / 60.0, true, 0.05);
  for (int k = 5; k < 10; ++k) b->OnRacketFrame(t0 + k / 60.0, true, 1.5);
  return t0 + 5 / 60.0;
}

TEST(IncomingBall, ASwingOpensItAndTheIncomingTrackBindsToIt) {
  IncomingBall b = Make();
  const double swing_t = Swing(&b, 0.0);
  ASSERT_TRUE(b.open());
  EXPECT_EQ(b.flight_id(), 1);
  EXPECT_TRUE(b.has_swing());
  EXPECT_DOUBLE_EQ(b.swing_t(), swing_t);
  EXPECT_TRUE(std::isinf(b.flight_start_t()));
  b.OnBallState(0.40, 7, kIncomingPos, kIncomingVel);
  EXPECT_EQ(b.flight_id(), 1);
  EXPECT_DOUBLE_EQ(b.flight_start_t(), 0.40);
  // The robot's return leaves on a new track: the ball is over; the next swing opens id 2.
  b.OnBallState(0.80, 8, Eigen::Vector3d(-1.6, 0, 1), Eigen::Vector3d(5, 0, 1));
  EXPECT_FALSE(b.open());
  Swing(&b, 1.0);
  EXPECT_EQ(b.flight_id(), 2);
}

TEST(IncomingBall, ALauncherBallOpensItWithoutASwing) {
  IncomingBall b = Make();
  b.OnBallState(0.1, 3, kIncomingPos, kIncomingVel);
  ASSERT_TRUE(b.open());
  EXPECT_FALSE(b.has_swing());
  EXPECT_EQ(b.flight_id(), 1);
  // A missed ball goes behind the robot: over, and it does not open another.
  b.OnBallState(0.6, 3, Eigen::Vector3d(-2.0, 0, 0.8), kIncomingVel);
  EXPECT_FALSE(b.open());
  b.OnBallState(0.605, 3, Eigen::Vector3d(-2.03, 0, 0.8), kIncomingVel);
  EXPECT_FALSE(b.open());
  EXPECT_EQ(b.flight_id(), 1);
  b.OnBallState(2.6, 4, kIncomingPos, kIncomingVel);  // the next serve
  EXPECT_EQ(b.flight_id(), 2);
}

TEST(IncomingBall, ABallOnTheFloorOpensNothingALowBallStruckUpwardsDoes) {
  // Table top 0.76 m plus the ball's 0.02 m: a track must be able to rise to 0.78 m.
  IncomingBall b(perception::SwingDetectorConfig{}, -1.9, 1.5, 0.5, 0.78, 9.81);
  // The robot's return, come back off the floor behind the opponent's end (a striking run's).
  b.OnBallState(0.10, 5, Eigen::Vector3d(2.62, 0.47, 0.03), Eigen::Vector3d(-2.57, 0.06, -1.15));
  EXPECT_FALSE(b.open());
  // Rising off the floor at 3.8 m/s: apex 0.03 + 3.8^2 / 19.62 = 0.766 m, still short of the top.
  b.OnBallState(0.15, 6, Eigen::Vector3d(2.5, 0.47, 0.03), Eigen::Vector3d(-2.5, 0.06, 3.8));
  EXPECT_FALSE(b.open());
  // A ball struck from 0.5 m at 3 m/s upwards rises to 0.96 m: in play.
  b.OnBallState(0.20, 7, Eigen::Vector3d(1.6, 0.0, 0.5), Eigen::Vector3d(-5.0, 0.0, 3.0));
  ASSERT_TRUE(b.open());
  EXPECT_EQ(b.flight_id(), 1);
  // Once bound, the same track stays the incoming ball even as it drops below the top.
  b.OnBallState(0.60, 7, Eigen::Vector3d(-1.5, 0.0, 0.7), Eigen::Vector3d(-4.0, 0.0, -2.0));
  EXPECT_TRUE(b.open());
  // Without the bound (the default) the floor ball opens one, as before.
  IncomingBall any = Make();
  any.OnBallState(0.10, 5, Eigen::Vector3d(2.62, 0.47, 0.03), Eigen::Vector3d(-2.57, 0.06, -1.15));
  EXPECT_TRUE(any.open());
}

TEST(IncomingBall, SlowTracksAndSwingsDuringAnIncomingBallDoNotCount) {
  IncomingBall b = Make();
  b.OnBallState(0.1, 3, kIncomingPos, Eigen::Vector3d(-0.8, 0.5, 0.0));  // clutter the filter followed
  EXPECT_FALSE(b.open());
  b.OnBallState(0.2, 4, kIncomingPos, kIncomingVel);
  ASSERT_TRUE(b.open());
  Swing(&b, 0.25);  // the opponent going back to its ready pose
  EXPECT_EQ(b.flight_id(), 1);
  // Perception restarts the same ball on a new track within the gap: the same incoming ball.
  b.OnBallState(0.45, 5, Eigen::Vector3d(-0.5, 0, 1), kIncomingVel);
  EXPECT_EQ(b.flight_id(), 1);
  EXPECT_DOUBLE_EQ(b.flight_start_t(), 0.2);
}

TEST(IncomingBall, AnUnseenBallIsGoneAfterTheGap) {
  IncomingBall b = Make();
  b.OnBallState(0.1, 3, kIncomingPos, kIncomingVel);
  b.OnRacketFrame(0.7, false, 0.0);
  EXPECT_FALSE(b.open());
}

TEST(SwingDetector, StartsOnlyAfterRestAndAtTheFirstFastFrame) {
  perception::SwingDetector d;
  EXPECT_FALSE(d.Update(0.0, 1.0));  // moving from the start: no rest seen
  for (int k = 1; k <= 3; ++k) EXPECT_FALSE(d.Update(k * 0.1, 0.1));
  EXPECT_FALSE(d.Update(0.4, 0.4));  // between rest and start speed
  EXPECT_TRUE(d.Update(0.5, 0.6));
  EXPECT_DOUBLE_EQ(d.start_t(), 0.5);
  EXPECT_FALSE(d.Update(0.6, 2.0));  // still the same swing
}

}  // namespace
}  // namespace ttbot::robot
