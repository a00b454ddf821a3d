// The contact's Jacobian against central finite differences of ApplyBallContact (rolling and
// sliding, on the static table and on a tilted, moving racket, with and without spin), and the
// closed forms of the table bounce at zero spin.
#include "models/ball_contact.h"

#include <gtest/gtest.h>

#include <vector>

namespace ttbot::models {
namespace {

using Mat6 = Eigen::Matrix<double, 6, 6>;
using Vec6 = Eigen::Matrix<double, 6, 1>;
using Eigen::Vector3d;

constexpr double kMass = 0.0027, kRadius = 0.02;

Vec6 Out(const ContactSurface& surface, const Vector3d& v, const Vector3d& w, ContactResult* r = nullptr) {
  BallState s;
  s.vel = v;
  s.spin = w;
  const ContactResult res = ApplyBallContact(surface, kMass, kRadius, &s);
  if (r) *r = res;
  Vec6 out;
  out << s.vel, s.spin;
  return out;
}

struct Case {
  const char* name;
  ContactSurface surface;
  Vector3d v, w;
  bool sliding;
};

ContactSurface Table() {
  ContactSurface t;
  t.restitution = 0.93;
  t.friction = 0.25;
  return t;
}

// A racket facing the ball (normal towards −x, tilted), pushing along its normal and sweeping
// sideways; rubber friction.
ContactSurface Racket() {
  ContactSurface r;
  r.normal = Vector3d(1.0, 0.15, 0.3).normalized();
  r.point_velocity = 3.0 * r.normal + Vector3d(0.0, 0.8, -0.4);
  r.restitution = 0.78;
  r.friction = 0.5;
  return r;
}

std::vector<Case> Cases() {
  return {
      {"table rolling", Table(), {0.5, 0.2, -3.0}, {5.0, -10.0, 3.0}, false},
      {"table rolling, no spin", Table(), {-1.0, 0.0, -3.0}, {0.0, 0.0, 0.0}, false},
      {"table sliding, backspin", Table(), {-6.0, 0.4, -2.0}, {0.0, -40.0, 0.0}, true},
      {"table sliding, topspin and sidespin", Table(), {-3.0, 1.0, -2.5}, {-30.0, 100.0, 20.0}, true},
      {"table sliding, no spin", Table(), {-6.0, 0.4, -2.0}, {0.0, 0.0, 0.0}, true},
      {"racket rolling", Racket(), {-5.0, 0.6, -1.0}, {0.0, 30.0, 5.0}, false},
      {"racket sliding (glancing)", Racket(), {-2.0, 20.0, -15.0}, {20.0, -60.0, 40.0}, true},
  };
}

TEST(BallContactTest, JacobianMatchesFiniteDifferences) {
  for (const Case& k : Cases()) {
    BallState before;
    before.vel = k.v;
    before.spin = k.w;
    ContactResult r;
    Out(k.surface, k.v, k.w, &r);
    ASSERT_TRUE(r.applied) << k.name;
    EXPECT_EQ(r.sliding, k.sliding) << k.name;
    const Mat6 J = BallContactJacobian(k.surface, kRadius, before, r);
    for (int j = 0; j < 6; ++j) {
      const double h = j < 3 ? 1e-6 : 1e-4;
      Vector3d vp = k.v, vm = k.v, wp = k.w, wm = k.w;
      (j < 3 ? vp : wp)(j % 3) += h;
      (j < 3 ? vm : wm)(j % 3) -= h;
      ContactResult rp, rm;
      const Vec6 d = (Out(k.surface, vp, wp, &rp) - Out(k.surface, vm, wm, &rm)) / (2 * h);
      ASSERT_EQ(rp.sliding, k.sliding) << k.name;  // the differences stay in one case
      ASSERT_EQ(rm.sliding, k.sliding) << k.name;
      EXPECT_LT((d - J.col(j)).norm(), 1e-7 * (1 + J.col(j).norm())) << k.name << " column " << j << "\n"
                                                                     << J.col(j).transpose() << "\n"
                                                                     << d.transpose();
    }
  }
}

TEST(BallContactTest, TableBounceWithoutSpinHasItsClosedForm) {
  const ContactSurface t = Table();
  const double e = t.restitution;
  BallState before;
  before.vel = Vector3d(-1.0, 0.3, -3.0);  // slow slip: rolling, v_t⁺ = 3/5 v_t
  ContactResult r;
  Out(t, before.vel, before.spin, &r);
  ASSERT_FALSE(r.sliding);
  const Mat6 J = BallContactJacobian(t, kRadius, before, r);
  Eigen::Matrix3d expected = Eigen::Vector3d(0.6, 0.6, -e).asDiagonal();
  EXPECT_EQ(Eigen::Matrix3d(J.topLeftCorner<3, 3>()), expected);
  // ω⁺_x = ω_x + 3/(2r) jt_y, jt = −0.4 u_t: ∂ω⁺_x/∂v_y = −0.6/r, ∂ω⁺_y/∂v_x = +0.6/r.
  EXPECT_NEAR(J(3, 1), -0.6 / kRadius, 1e-12);
  EXPECT_NEAR(J(4, 0), 0.6 / kRadius, 1e-12);
  EXPECT_EQ(J(5, 5), 1.0);  // no torsional friction
}

TEST(BallContactTest, NoImpulseMeansIdentity) {
  const ContactSurface t = Table();
  BallState before;
  before.vel = Vector3d(-1.0, 0.3, 2.0);  // leaving the table
  ContactResult r;
  Out(t, before.vel, before.spin, &r);
  ASSERT_FALSE(r.applied);
  EXPECT_EQ(BallContactJacobian(t, kRadius, before, r), Mat6::Identity());
}

}  // namespace
}  // namespace ttbot::models
