// The striking-point set H (eq. 1 of the striking-point paper) against a brute-force filter of
// the prediction's samples, and VirtualPlaneSelector against a brute-force argmin.
#include "prediction/striking_points.h"

#include <gtest/gtest.h>

#include "support/allocation_counter.h"

#include <atomic>
#include <cmath>
#include <cstdlib>
#include <limits>
#include <memory>
#include <new>
#include <vector>


namespace ttbot::prediction {
namespace {

struct Serve {
  Eigen::Vector3d pos, vel, spin;
  bool crossing_in_workspace;  // with the box of Pinned()
};

// Each bounces once on the robot's half and crosses x = −1.7 (flight_predictor_test checks the
// predictions against the truth); the first ones cross below the default box.
std::vector<Serve> Serves() {
  return {
      {{1.2, 0.1, 1.10}, {-5.5, -0.2, 0.8}, {0, 0, 0}, false},     // crosses at z ≈ 0.78
      {{1.2, 0.1, 1.15}, {-6.0, -0.3, 0.3}, {0, -80, 0}, false},   // z ≈ 0.73
      {{1.2, -0.2, 1.2}, {-7.0, 0.4, -0.5}, {0, 100, 0}, true},
      {{1.2, 0.0, 1.1}, {-6.5, 0.0, 0.3}, {0, 0, 60}, true},
      {{1.25, 0.3, 1.15}, {-8.0, -0.5, -0.8}, {0, 150, 30}, true},
      {{1.2, 0.1, 1.00}, {-6.0, 0.2, -2.5}, {0, -100, 0}, true},
  };
}

// The plane and box these serves were chosen for (the defaults may move with calibration).
PredictionConfig Pinned() {
  PredictionConfig c;
  c.hitting_plane_x = -1.7;
  c.workspace.box_min = {-1.8, -0.75, 0.85};
  c.workspace.box_max = {-1.6, 0.75, 1.3};
  return c;
}

BallSample Start(const Serve& s, double t = 5.0) { return BallSample{t, s.pos, s.vel, s.spin}; }

StrikingPoint ToPoint(const BallSample& s) { return StrikingPoint{s.t, s.pos, s.vel}; }

bool Same(const StrikingPoint& a, const StrikingPoint& b) { return a.t == b.t && a.pos == b.pos && a.vel == b.vel; }

// Eq. 1 written out: the samples (and the crossing) with t_b < t < t_b2, t ≥ t_now + t_react,
// p ∈ W, in increasing t. Independent of BuildStrikingPointSet's merge.
std::vector<StrikingPoint> BruteForceH(const FlightPrediction& p, const PredictionConfig& c, double t_now,
                                       int* crossing_index) {
  std::vector<StrikingPoint> h;
  *crossing_index = -1;
  if (!p.valid) return h;
  const double t_b = p.bounces[p.robot_bounce].in.t;
  const double t_b2 = p.robot_bounce + 1 < p.n_bounces ? p.bounces[p.robot_bounce + 1].in.t
                                                       : std::numeric_limits<double>::infinity();
  auto ok = [&](const BallSample& s) {
    return s.t > t_b && s.t < t_b2 && s.t >= t_now + c.min_reaction_time && c.workspace.Contains(s.pos);
  };
  bool crossing_done = !ok(p.crossing);
  for (int i = 0; i < p.n_samples; ++i) {
    const BallSample& s = p.samples[i];
    if (!crossing_done && p.crossing.t <= s.t) {
      *crossing_index = static_cast<int>(h.size());
      h.push_back(ToPoint(p.crossing));
      crossing_done = true;
      if (p.crossing.t == s.t) continue;
    }
    if (ok(s)) h.push_back(ToPoint(s));
  }
  if (!crossing_done) {
    *crossing_index = static_cast<int>(h.size());
    h.push_back(ToPoint(p.crossing));
  }
  return h;
}

void ExpectMatchesEq1(const FlightPrediction& p, const PredictionConfig& c, double t_now, const StrikingPointSet& set) {
  int ref_crossing = -1;
  const std::vector<StrikingPoint> ref = BruteForceH(p, c, t_now, &ref_crossing);
  ASSERT_EQ(set.size, static_cast<int>(ref.size()));
  EXPECT_FALSE(set.truncated);
  EXPECT_EQ(set.plane_x, c.hitting_plane_x);
  EXPECT_EQ(set.plane_crossing_index, ref_crossing);
  const double t_b = p.bounces[p.robot_bounce].in.t;
  for (int i = 0; i < set.size; ++i) {
    const StrikingPoint& h = set.points[i];
    EXPECT_TRUE(Same(h, ref[i])) << i;
    EXPECT_TRUE(c.workspace.Contains(h.pos)) << i;
    EXPECT_GT(h.t, t_b) << i;
    EXPECT_GE(h.t, t_now + c.min_reaction_time) << i;
    if (p.robot_bounce + 1 < p.n_bounces) EXPECT_LT(h.t, p.bounces[p.robot_bounce + 1].in.t) << i;
    if (i > 0) EXPECT_GT(h.t, set.points[i - 1].t) << i;
  }
  if (set.plane_crossing_index >= 0) {
    EXPECT_TRUE(Same(set.points[set.plane_crossing_index], ToPoint(p.crossing)));
    EXPECT_NEAR(set.points[set.plane_crossing_index].pos.x(), c.hitting_plane_x, 1e-12);
  }
}

class StrikingPointsTest : public testing::Test {
 protected:
  std::unique_ptr<FlightPrediction> p_ = std::make_unique<FlightPrediction>();
  std::unique_ptr<StrikingPointSet> set_ = std::make_unique<StrikingPointSet>();
  VirtualPlaneSelector selector_;
};

TEST_F(StrikingPointsTest, SetIsEq1AndSelectorTakesTheCrossing) {
  const PredictionConfig c = Pinned();
  FlightPredictor predictor(c);
  for (const Serve& s : Serves()) {
    SCOPED_TRACE(testing::Message() << "serve " << s.pos.transpose() << " | " << s.vel.transpose());
    predictor.Predict(Start(s), p_.get());
    ASSERT_TRUE(p_->valid);
    const double t_b = p_->bounces[p_->robot_bounce].in.t;
    for (double t_now : {5.0, t_b, p_->crossing.t - 0.05}) {
      BuildStrikingPointSet(*p_, c, t_now, set_.get());
      ExpectMatchesEq1(*p_, c, t_now, *set_);
      EXPECT_EQ(set_->plane_crossing_index >= 0, s.crossing_in_workspace);
      StrikingPoint h;
      if (s.crossing_in_workspace) {
        ASSERT_TRUE(selector_.Select(*set_, &h));
        EXPECT_TRUE(Same(h, ToPoint(p_->crossing)));
      }
    }
  }
}

// Brute-force argmin |p_x − x_h|, earliest on ties.
int Nearest(const StrikingPointSet& set) {
  int best = -1;
  for (int i = 0; i < set.size; ++i)
    if (best < 0 || std::abs(set.points[i].pos.x() - set.plane_x) < std::abs(set.points[best].pos.x() - set.plane_x))
      best = i;
  return best;
}

TEST_F(StrikingPointsTest, SelectorTakesNearestWhenCrossingIsOutsideTheWorkspace) {
  PredictionConfig c = Pinned();
  c.workspace.box_max[0] = -1.71;  // the plane x = −1.7 lies just in front of the box
  FlightPredictor predictor(c);
  int n_checked = 0;
  for (const Serve& s : Serves()) {
    predictor.Predict(Start(s), p_.get());
    BuildStrikingPointSet(*p_, c, 5.0, set_.get());
    ExpectMatchesEq1(*p_, c, 5.0, *set_);
    EXPECT_EQ(set_->plane_crossing_index, -1);
    if (set_->size == 0) continue;
    StrikingPoint h;
    ASSERT_TRUE(selector_.Select(*set_, &h));
    EXPECT_TRUE(Same(h, set_->points[Nearest(*set_)]));
    EXPECT_TRUE(Same(h, set_->points[0]));  // x decreases: the first point in the box
    EXPECT_LE(h.pos.x(), -1.71);
    ++n_checked;
  }
  EXPECT_GE(n_checked, 3);
}

TEST_F(StrikingPointsTest, SelectorTakesNearestWhenCrossingIsTooSoon) {
  const PredictionConfig c = Pinned();
  FlightPredictor predictor(c);
  const Serve s = Serves()[2];
  predictor.Predict(Start(s), p_.get());
  ASSERT_TRUE(p_->valid);
  // The crossing is within the reaction time: H keeps the later points beyond the plane.
  const double t_now = p_->crossing.t - 0.5 * c.min_reaction_time;
  BuildStrikingPointSet(*p_, c, t_now, set_.get());
  ExpectMatchesEq1(*p_, c, t_now, *set_);
  ASSERT_GT(set_->size, 0);
  EXPECT_EQ(set_->plane_crossing_index, -1);
  StrikingPoint h;
  ASSERT_TRUE(selector_.Select(*set_, &h));
  EXPECT_TRUE(Same(h, set_->points[Nearest(*set_)]));
  EXPECT_LT(h.pos.x(), c.hitting_plane_x);
  EXPECT_GE(h.t, t_now + c.min_reaction_time);
}

TEST_F(StrikingPointsTest, NothingToStrikeGivesEmptySet) {
  PredictionConfig c = Pinned();
  FlightPredictor predictor(c);
  StrikingPoint h{-1.0, Eigen::Vector3d::Constant(7.0), Eigen::Vector3d::Constant(8.0)};
  const StrikingPoint untouched = h;
  // Moving away.
  predictor.Predict(BallSample{0.0, {-1.0, 0.0, 1.0}, {5.0, 0.0, 1.0}, {0, 0, 0}}, p_.get());
  ASSERT_FALSE(p_->valid);
  BuildStrikingPointSet(*p_, c, 0.0, set_.get());
  EXPECT_EQ(set_->size, 0);
  EXPECT_EQ(set_->plane_crossing_index, -1);
  EXPECT_FALSE(selector_.Select(*set_, &h));
  EXPECT_TRUE(Same(h, untouched));
  // Valid, but the workspace is elsewhere.
  c.workspace.box_min = {-1.8, 2.0, 0.85};
  c.workspace.box_max = {-1.6, 3.0, 1.3};
  FlightPredictor far(c);
  far.Predict(Start(Serves()[2]), p_.get());
  ASSERT_TRUE(p_->valid);
  BuildStrikingPointSet(*p_, c, 5.0, set_.get());
  EXPECT_EQ(set_->size, 0);
  EXPECT_FALSE(selector_.Select(*set_, &h));
  EXPECT_TRUE(Same(h, untouched));
  // Valid, but all of it is too late for a reaction.
  BuildStrikingPointSet(*p_, PredictionConfig{}, 100.0, set_.get());
  EXPECT_EQ(set_->size, 0);
}

// A hand-made prediction whose robot-half bounce falls on a sample instant: that sample is the
// ball on the table (t_b < t in eq. 1 is strict), the crossing is merged in time order.
TEST_F(StrikingPointsTest, HandMadePredictionIsFilteredByEq1) {
  PredictionConfig c = Pinned();
  c.min_reaction_time = 0.0;
  c.workspace.box_min = {-5.0, -5.0, 0.0};
  c.workspace.box_max = {5.0, 5.0, 5.0};
  FlightPrediction& p = *p_;
  p.n_samples = 0;
  for (int i = 0; i < 6; ++i)
    p.samples[p.n_samples++] = BallSample{0.1 * i, {-0.4 * i, 0.0, 1.0}, {-4.0, 0.0, 0.0}, {0, 0, 0}};
  p.n_bounces = 1;
  p.bounces[0].in = p.samples[2];
  p.bounces[0].out = p.samples[2];
  p.bounces[0].robot_half = true;
  p.bounces[0].next_sample = 2;  // the sample on the bounce instant
  p.robot_bounce = 0;
  p.crossed_plane = true;
  p.crossing = BallSample{0.325, {-1.7, 0.0, 1.0}, {-4.0, 0.0, 0.0}, {0, 0, 0}};
  p.crossing_sample = 3;
  p.valid = true;
  BuildStrikingPointSet(p, c, 0.0, set_.get());
  ASSERT_EQ(set_->size, 4);
  EXPECT_EQ(set_->points[0].t, 0.1 * 3);
  EXPECT_EQ(set_->points[1].t, 0.325);
  EXPECT_EQ(set_->plane_crossing_index, 1);
  EXPECT_EQ(set_->points[2].t, 0.1 * 4);
  EXPECT_EQ(set_->points[3].t, 0.1 * 5);
  ExpectMatchesEq1(p, c, 0.0, *set_);
}

TEST_F(StrikingPointsTest, SelectorBreaksTiesTowardsTheEarliest) {
  StrikingPointSet& set = *set_;
  set.Clear();
  set.plane_x = 0.0;
  set.Push(StrikingPoint{1.0, {0.5, 0.0, 1.0}, {-1, 0, 0}});
  set.Push(StrikingPoint{1.1, {0.7, 0.0, 1.0}, {-1, 0, 0}});
  set.Push(StrikingPoint{1.2, {-0.5, 0.0, 1.0}, {-1, 0, 0}});
  StrikingPoint h;
  ASSERT_TRUE(selector_.Select(set, &h));
  EXPECT_EQ(h.t, 1.0);
  set.points[1].pos.x() = -0.25;
  ASSERT_TRUE(selector_.Select(set, &h));
  EXPECT_EQ(h.t, 1.1);
  // An explicit crossing wins even when another point is nearer.
  set.plane_crossing_index = 2;
  ASSERT_TRUE(selector_.Select(set, &h));
  EXPECT_EQ(h.t, 1.2);
}

TEST_F(StrikingPointsTest, SphereWorkspace) {
  PredictionConfig c = Pinned();
  c.workspace.shape = WorkspaceShape::kSphere;
  FlightPredictor predictor(c);
  for (const Serve& s : Serves()) {
    predictor.Predict(Start(s), p_.get());
    BuildStrikingPointSet(*p_, c, 5.0, set_.get());
    ExpectMatchesEq1(*p_, c, 5.0, *set_);
    EXPECT_GT(set_->size, 0);
    for (int i = 0; i < set_->size; ++i)
      EXPECT_LE((set_->points[i].pos - Eigen::Vector3d(-2.0, 0.0, 1.4)).norm(), 1.0);
  }
}

// A workspace over the robot's half and a plane over the table: the ball bounces again after
// the crossing, and H ends at that second bounce.
TEST_F(StrikingPointsTest, SetEndsAtTheNextBounce) {
  PredictionConfig c = Pinned();
  c.hitting_plane_x = -1.0;
  c.workspace.box_min = {-1.8, -0.8, 0.78};
  c.workspace.box_max = {-0.2, 0.8, 1.5};
  FlightPredictor predictor(c);
  predictor.Predict(BallSample{0.0, {1.2, 0.2, 1.0}, {-4.5, -0.2, -1.5}, {0, 0, 0}}, p_.get());
  ASSERT_TRUE(p_->valid);
  ASSERT_EQ(p_->n_bounces, 3);
  ASSERT_EQ(p_->robot_bounce, 1);
  const double t_b2 = p_->bounces[2].in.t;
  ASSERT_GT(t_b2, p_->crossing.t);
  BuildStrikingPointSet(*p_, c, 0.0, set_.get());
  ExpectMatchesEq1(*p_, c, 0.0, *set_);
  ASSERT_GT(set_->size, 0);
  EXPECT_LT(set_->points[set_->size - 1].t, t_b2);
  EXPECT_GE(set_->plane_crossing_index, 0);
  // The bound matters: samples after t_b2 are in the workspace too.
  int later_inside = 0;
  for (int i = 0; i < p_->n_samples; ++i)
    later_inside += p_->samples[i].t > t_b2 && c.workspace.Contains(p_->samples[i].pos);
  EXPECT_GT(later_inside, 0);
}

TEST_F(StrikingPointsTest, CapacityTruncatesTheLatest) {
  PredictionConfig c = Pinned();
  c.dt = 0.0005;
  c.horizon = 1.0;
  c.workspace.box_min = {-3.0, -2.0, 0.0};
  c.workspace.box_max = {0.0, 2.0, 3.0};
  FlightPredictor predictor(c);
  predictor.Predict(Start(Serves()[2]), p_.get());
  ASSERT_TRUE(p_->valid);
  BuildStrikingPointSet(*p_, c, 5.0, set_.get());
  EXPECT_TRUE(set_->truncated);
  EXPECT_EQ(set_->size, StrikingPointSet::kCapacity);
  const double t_b = p_->bounces[p_->robot_bounce].in.t;
  EXPECT_GT(set_->points[0].t, t_b);
  EXPECT_LT(set_->points[0].t, t_b + c.dt + 1e-12);
  for (int i = 1; i < set_->size; ++i) EXPECT_GT(set_->points[i].t, set_->points[i - 1].t);
}

TEST_F(StrikingPointsTest, BuildAndSelectDoNotAllocate) {
  const PredictionConfig c = Pinned();
  FlightPredictor predictor(c);
  StrikingPoint h;
  const std::vector<Serve> serves = Serves();
  const long before = ttbot::test_support::Allocations();
  for (const Serve& s : serves) {
    predictor.Predict(Start(s), p_.get());
    BuildStrikingPointSet(*p_, c, 5.0, set_.get());
    selector_.Select(*set_, &h);
  }
  EXPECT_EQ(ttbot::test_support::Allocations() - before, 0);
  auto probe = std::make_unique<double>(1.0);
  EXPECT_GT(ttbot::test_support::Allocations() - before, 0);
}

}  // namespace
}  // namespace ttbot::prediction
