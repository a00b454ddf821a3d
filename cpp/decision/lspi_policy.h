#pragma once
// The learned reaction policy of the anticipation paper (Wang et al. 2011; ALGORITHMS.md part A):
// greedy in a linear Q function learned by LSPI (Algorithm 1) or Online LSTD-Q (Algorithm 2),
// python/ttbot/anticipation/ (lspi.py, online_lstdq.py). Its model arrives as a policy_model_t
// (msgs/policy_model_t.lcm; wire/policy_model_message.h), from a file at start or pushed.
//
// Q^(s, a; w) = phi(s, a)^T w over Gaussian RBFs of the state, one block of K weights per action
// (Sec. IV-B's basis with sigma_a small; python/ttbot/anticipation/rbf_basis.py is the reference
// this reproduces, in the same order of operations):
//
//   x = DecisionStateVector(in) (decision_state.h), s_i = x[state_index[i]], i < n
//   u_i = (s_i - offset_i) / scale_i
//   psi_k = exp(-sum_i (u_i - centres_ki)^2 / (2 sigma_s^2)),  k < K
//   Q(s, a) = sum_k w[a K + k] psi_k,  a = 0 wait, 1 forehand, 2 middle, 3 backhand
//   (w[4K], w[4K + 1]: the terminal indicators, Q(s_0) and Q(s_1); not needed to decide)
//
// Decide, at a racket-frame step: a* = argmax_a Q(s, a), ties to the lowest action (so wait wins
// a tie with a pose; a NaN in the state makes every comparison false and the policy waits); with
// probability epsilon (the model's) the step explores instead: one of the other three actions,
// uniformly, from the policy's own Rng (common/random.h), and Decision.explore is set. The
// uniform draw is made only when epsilon > 0, so a greedy policy never touches its Rng.
// At a ball-state step (from_racket_frame false) it waits: the MDP's decision steps are the
// racket frames (60 Hz) the episodes are made of (episodes.py), and the racket frames go on
// through the whole decision window (robot/incoming_ball.h), so an extra 200 Hz step would be
// one the learner never saw; moving there would also change the reaction time the outcome
// tables were simulated with. Before perception has seen the opponent's swing start (has_swing
// false) it waits too: the episodes start at the first frame with a perceived swing
// (python/ttbot/anticipation/mdp_states.py), so a state before it was never learned on, and far
// from every centre the four Q^ are all ~0 and their argmax would be noise.
//
// Cost: K (n + 4) multiply-adds and K exponentials per step; allocation-free.

#include <array>
#include <cstdint>
#include <vector>

#include <Eigen/Core>

#include "common/random.h"
#include "decision/decision_state.h"
#include "decision/preparation_policy.h"

namespace ttbot::decision {

inline constexpr int kNumActions = 4;  ///< decision_t.ACTION_*

/// The learned model, as policy_model_t carries it.
struct LspiPolicyModel {
  int64_t version = 0;
  std::vector<int> state_index;  ///< (n) entries of the decision state, distinct, 0..kDecisionStateSize-1
  Eigen::VectorXd offset;        ///< (n)
  Eigen::VectorXd scale;         ///< (n) > 0
  Eigen::MatrixXd centres;       ///< (K, n) standardised
  double sigma_s = 1.0;          ///< > 0, standardised units
  Eigen::VectorXd weights;       ///< (4K + 2)
  double epsilon = 0.0;          ///< exploration probability, [0, 1]
  int n_samples = 0;             ///< LSPI samples behind the weights (information)

  int n_state() const { return static_cast<int>(state_index.size()); }
  int n_centres() const { return static_cast<int>(centres.rows()); }
};

class LspiPolicy final : public PreparationPolicy {
 public:
  /// Throws std::invalid_argument naming the field when the model is inconsistent (sizes, an
  /// index outside the decision state or repeated, a non-finite number, scale or sigma_s not > 0,
  /// epsilon outside [0, 1]). `seed`: the exploration Rng's.
  LspiPolicy(const LspiPolicyModel& model, uint64_t seed);

  Decision Decide(const DecisionInput& in) override;
  int64_t version() const override { return version_; }

  /// Q^(s, a), a = 0..3, of a decision state x[0..kDecisionStateSize-1]. Allocation-free.
  void QValues(const double* x, double q[kNumActions]) const;
  /// argmax_a q[a], the lowest action on a tie (and wait when a value is NaN).
  static int Greedy(const double q[kNumActions]);

  int n_state() const { return n_; }
  int n_centres() const { return K_; }
  double epsilon() const { return epsilon_; }

 private:
  int64_t version_ = 0;
  int n_ = 0, K_ = 0;
  std::array<int, kDecisionStateSize> index_{};
  std::array<double, kDecisionStateSize> offset_{}, scale_{};
  std::vector<double> centres_;  // (K, n) row-major
  std::vector<double> w_;        // (K, 4): w_[4k + a] = w[a K + k], so that a step reads it in order
  double two_sigma2_ = 2.0;
  double epsilon_ = 0.0;
  common::Rng rng_;
  std::array<double, kDecisionStateSize> x_{};  // the step's decision state
};

}  // namespace ttbot::decision
