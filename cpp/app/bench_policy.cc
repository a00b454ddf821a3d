#include "app/bench_policy.h"

#include <random>
#include <vector>

#include "decision/lspi_policy.h"

namespace ttbot::bench {
namespace {

constexpr int kCentres = 200;  // the top of policy_cv.py's grid and then some: dim phi = 802
const int kStateIndex[] = {0, 2, 3, 4, 5, 6, 25};  // policy_model.py's DEFAULT_STATE_INDEX

// A model of random numbers: its decisions mean nothing, its sizes (and so its cost) are those of
// a learned one.
decision::LspiPolicyModel RandomModel(std::mt19937_64* rng) {
  std::normal_distribution<double> normal(0.0, 1.0);
  decision::LspiPolicyModel m;
  m.version = 1;
  m.state_index.assign(std::begin(kStateIndex), std::end(kStateIndex));
  const int n = m.n_state();
  m.offset = Eigen::VectorXd::Zero(n);
  m.scale = Eigen::VectorXd::Ones(n);
  m.centres.resize(kCentres, n);
  for (int k = 0; k < kCentres; ++k)
    for (int i = 0; i < n; ++i) m.centres(k, i) = normal(*rng);
  m.sigma_s = 1.0;
  m.weights.resize(decision::kNumActions * kCentres + 2);
  for (int j = 0; j < m.weights.size(); ++j) m.weights[j] = normal(*rng);
  m.epsilon = 0.05;
  return m;
}

}  // namespace

Result BenchPolicyStep(double seconds) {
  std::mt19937_64 rng(13);
  decision::LspiPolicy p(RandomModel(&rng), 7);
  // Racket-frame steps at states spread over the centres.
  std::normal_distribution<double> normal(0.0, 1.0);
  std::vector<decision::DecisionInput> inputs(1024);
  for (auto& in : inputs) {
    in.from_racket_frame = true;
    in.has_swing = true;
    in.time_since_swing = normal(rng);
    in.target.valid = true;
    in.target.mean_x = normal(rng);
    in.target.mean_z = normal(rng);
    in.target.var_x = normal(rng);
    in.target.var_z = normal(rng);
    in.t = normal(rng);
    in.flight_start_t = 0.0;
  }
  std::size_t k = 0;
  Result r = Measure("policy_step", seconds, [&] {
    const decision::Decision d = p.Decide(inputs[k++ % inputs.size()]);
    DoNotOptimize(d.move);
  });
  r.note = "n " + std::to_string(p.n_state()) + ", K " + std::to_string(p.n_centres()) + " (dim phi " +
           std::to_string(decision::kNumActions * p.n_centres() + 2) + "), epsilon 0.05, goal p99 <= " +
           Num(kPolicyStepP99GoalUs) + " us";
  r.extra_json = "\"p99_goal_us\": " + Num(kPolicyStepP99GoalUs);
  return r;
}

}  // namespace ttbot::bench
