// The learned reaction policy (decision/lspi_policy.h): Q^ against a hand-computed value and an
// independent Eigen evaluation of the formula, the greedy choice and its ties, waiting at ball-state
// steps, epsilon-greedy exploration's frequencies and determinism, the model's checks, and no
// allocation per step.
#include "decision/lspi_policy.h"

#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <stdexcept>
#include <string>
#include <vector>

#include "support/allocation_counter.h"
#include "support/random_policy_model.h"

namespace ttbot::decision {
namespace {

// Q^ written out with Eigen from the header's formula, independently of LspiPolicy's loops.
std::array<double, kNumActions> ReferenceQ(const LspiPolicyModel& m, const std::vector<double>& x) {
  const int n = m.n_state(), K = m.n_centres();
  Eigen::VectorXd u(n);
  for (int i = 0; i < n; ++i) u[i] = (x[m.state_index[i]] - m.offset[i]) / m.scale[i];
  Eigen::VectorXd psi(K);
  for (int k = 0; k < K; ++k)
    psi[k] = std::exp(-(u - m.centres.row(k).transpose()).squaredNorm() / (2 * m.sigma_s * m.sigma_s));
  std::array<double, kNumActions> q;
  for (int a = 0; a < kNumActions; ++a) q[a] = m.weights.segment(a * K, K).dot(psi);
  return q;
}

// A decision input whose state vector has the model's entries set from x (the others as given).
DecisionInput InputFor(const std::vector<double>& x) {
  DecisionInput in;
  in.from_racket_frame = true;
  in.has_swing = true;
  in.time_since_swing = x[0];
  in.target.valid = x[2] > 0;
  in.target.mean_x = x[3];
  in.target.mean_z = x[4];
  in.target.var_x = x[5];
  in.target.var_z = x[6];
  in.t = 10.0;
  in.flight_start_t = 10.0 - x[25];
  return in;
}

TEST(LspiPolicy, QOfOneCentreIsTheHandComputedValue) {
  LspiPolicyModel m;
  m.state_index = {3};
  m.offset = Eigen::VectorXd::Constant(1, 0.5);
  m.scale = Eigen::VectorXd::Constant(1, 2.0);
  m.centres = Eigen::MatrixXd::Constant(1, 1, 0.25);
  m.sigma_s = 0.5;
  m.weights.resize(6);
  m.weights << 1.0, 2.0, -3.0, 0.5, -1.0, 1.0;
  LspiPolicy p(m, 1);
  std::vector<double> x(kDecisionStateSize, 0.0);
  x[3] = 2.0;  // u = 0.75, |u - c|^2 = 0.25, psi = exp(-0.25 / 0.5)
  double q[kNumActions];
  p.QValues(x.data(), q);
  const double psi = std::exp(-0.5);
  EXPECT_DOUBLE_EQ(q[0], psi);
  EXPECT_DOUBLE_EQ(q[1], 2 * psi);
  EXPECT_DOUBLE_EQ(q[2], -3 * psi);
  EXPECT_DOUBLE_EQ(q[3], 0.5 * psi);
  DecisionInput in;
  in.from_racket_frame = true;
  in.has_swing = true;
  in.target.mean_x = 2.0;  // state entry 3
  const Decision d = p.Decide(in);
  EXPECT_TRUE(d.move);
  EXPECT_EQ(d.pose, PreparationPose::kForehand);  // action 1, the largest Q
  EXPECT_FALSE(d.explore);
  EXPECT_EQ(p.version(), 0);
  // Before the opponent's swing is seen the policy waits (the episodes start at its first frame).
  in.has_swing = false;
  EXPECT_FALSE(p.Decide(in).move);
}

TEST(LspiPolicy, QEqualsTheFormulaAndDecideMovesOnTheGreedyAction) {
  const LspiPolicyModel m = test_support::RandomPolicyModel(40);
  LspiPolicy p(m, 3);
  EXPECT_EQ(p.version(), 42);
  std::mt19937_64 rng(7);
  int actions[kNumActions] = {0, 0, 0, 0};
  for (int trial = 0; trial < 500; ++trial) {
    const std::vector<double> x = test_support::RandomDecisionState(m, &rng);
    DecisionInput in = InputFor(x);
    std::vector<double> state(kDecisionStateSize);
    DecisionStateVector(in, state.data());  // the state Decide sees
    double q[kNumActions];
    p.QValues(state.data(), q);
    const auto ref = ReferenceQ(m, state);
    for (int a = 0; a < kNumActions; ++a) EXPECT_NEAR(q[a], ref[a], 1e-12 * (1 + std::abs(ref[a])));
    int best = 0;
    for (int a = 1; a < kNumActions; ++a)
      if (ref[a] > ref[best]) best = a;
    const Decision d = p.Decide(in);
    EXPECT_EQ(ActionOf(d), best);
    EXPECT_FALSE(d.explore);
    ++actions[best];
    in.from_racket_frame = false;  // the same state at a ball-state step: the MDP's steps are racket frames
    EXPECT_FALSE(p.Decide(in).move);
  }
  for (int a = 0; a < kNumActions; ++a) EXPECT_GT(actions[a], 20) << "action " << a << " never greedy";
}

TEST(LspiPolicy, TiesGoToTheLowestActionAndNaNWaits) {
  const double zero[kNumActions] = {0, 0, 0, 0};
  const double poses[kNumActions] = {0, 1, 1, 0.5};
  const double wait_ties[kNumActions] = {1, 1, 0, 1};
  const double nan = std::nan("");
  const double all_nan[kNumActions] = {nan, nan, nan, nan};
  EXPECT_EQ(LspiPolicy::Greedy(zero), 0);
  EXPECT_EQ(LspiPolicy::Greedy(poses), 1);
  EXPECT_EQ(LspiPolicy::Greedy(wait_ties), 0);
  EXPECT_EQ(LspiPolicy::Greedy(all_nan), 0);
  // A NaN in a state entry the model reads: every Q is NaN, the policy waits.
  LspiPolicy p(test_support::RandomPolicyModel(10), 1);
  DecisionInput in;
  in.from_racket_frame = true;
  in.target.var_x = nan;
  EXPECT_FALSE(p.Decide(in).move);
}

TEST(LspiPolicy, EpsilonGreedyExploresAtItsRateAmongTheOtherActions) {
  const double eps = 0.3;
  const LspiPolicyModel m = test_support::RandomPolicyModel(20, eps);
  std::mt19937_64 rng(5);
  const DecisionInput in = InputFor(test_support::RandomDecisionState(m, &rng));
  LspiPolicy greedy_policy(test_support::RandomPolicyModel(20, 0.0), 1);
  const int greedy = ActionOf(greedy_policy.Decide(in));
  LspiPolicy p(m, 99), same(m, 99), other(m, 100);
  const int N = 30000;
  int explored = 0, differs_from_other = 0;
  int count[kNumActions] = {0, 0, 0, 0};
  for (int i = 0; i < N; ++i) {
    const Decision d = p.Decide(in);
    const Decision e = same.Decide(in);
    EXPECT_EQ(ActionOf(d), ActionOf(e));  // one seed, one stream
    EXPECT_EQ(d.explore, e.explore);
    differs_from_other += ActionOf(other.Decide(in)) != ActionOf(d);
    if (!d.explore) {
      EXPECT_EQ(ActionOf(d), greedy);
      continue;
    }
    ++explored;
    EXPECT_NE(ActionOf(d), greedy);  // exploring changes the action
    ++count[ActionOf(d)];
  }
  const double sd = std::sqrt(eps * (1 - eps) / N);
  EXPECT_NEAR(explored / double(N), eps, 4 * sd);
  for (int a = 0; a < kNumActions; ++a) {
    if (a == greedy) continue;
    EXPECT_NEAR(count[a] / double(explored), 1.0 / 3.0, 4 * std::sqrt((2.0 / 9.0) / explored)) << "action " << a;
  }
  EXPECT_GT(differs_from_other, N / 10);  // another seed, another stream
  // epsilon 0 draws nothing: two seeds decide alike, and never explore.
  LspiPolicy g1(test_support::RandomPolicyModel(20, 0.0), 1), g2(test_support::RandomPolicyModel(20, 0.0), 2);
  for (int i = 0; i < 100; ++i) {
    const Decision a = g1.Decide(in), b = g2.Decide(in);
    EXPECT_EQ(ActionOf(a), ActionOf(b));
    EXPECT_FALSE(a.explore || b.explore);
  }
}

TEST(LspiPolicy, ADecisionStepAllocatesNothing) {
  const LspiPolicyModel m = test_support::RandomPolicyModel(200, 0.1);
  LspiPolicy p(m, 4);
  std::mt19937_64 rng(2);
  std::vector<DecisionInput> inputs;
  for (int i = 0; i < 64; ++i) inputs.push_back(InputFor(test_support::RandomDecisionState(m, &rng)));
  int moves = 0;
  const long before = test_support::Allocations();
  for (int i = 0; i < 2000; ++i) moves += p.Decide(inputs[i % inputs.size()]).move;
  EXPECT_EQ(test_support::Allocations(), before);
  EXPECT_GT(moves, 0);
}

std::string Refusal(const LspiPolicyModel& m) {
  try {
    LspiPolicy p(m, 1);
  } catch (const std::invalid_argument& e) {
    return e.what();
  }
  return "";
}

TEST(LspiPolicy, AnInconsistentModelIsRefusedWithTheReason) {
  const LspiPolicyModel good = test_support::RandomPolicyModel(5);
  EXPECT_EQ(Refusal(good), "");
  LspiPolicyModel m = good;
  m.weights.resize(21);
  EXPECT_EQ(Refusal(m), "LspiPolicy: weights has 21 entries, 4K + 2 = 22");
  m = good;
  m.state_index[2] = 27;
  EXPECT_EQ(Refusal(m), "LspiPolicy: state_index[2] is 27, not an entry of the decision state (0..26)");
  m = good;
  m.state_index[3] = m.state_index[1];
  EXPECT_EQ(Refusal(m), "LspiPolicy: state_index[3] repeats entry 2");
  m = good;
  m.scale[4] = 0.0;
  EXPECT_EQ(Refusal(m), "LspiPolicy: scale[4] must be finite and > 0");
  m = good;
  m.weights[7] = std::nan("");
  EXPECT_EQ(Refusal(m), "LspiPolicy: weights has a non-finite value");
  m = good;
  m.epsilon = 1.5;
  EXPECT_EQ(Refusal(m), "LspiPolicy: epsilon must be in [0, 1]");
  m = good;
  m.centres.resize(5, 3);
  EXPECT_EQ(Refusal(m), "LspiPolicy: offset, scale and centres must have n_state = 7 columns");
}

}  // namespace
}  // namespace ttbot::decision
