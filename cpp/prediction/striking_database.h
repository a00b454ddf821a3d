#pragma once
// The striking-point paper's database of prior striking points and the reward estimate it gives
// a prospective striking point (Huang et al., IROS 2015, Sec. II-A; ALGORITHMS.md part B).
//
// D holds N ≤ U_N entries (p^i, R^i): a striking position [m] and its accumulated reward. The
// paper's h is 7-D, but its database stores the position only ("f_h equals f_p of eq. 12"), so the
// kernel here is eq. (4) on positions:
//
//   f(p, p^i) = exp{−½ (p − p^i)ᵀ Σ_h (p − p^i)},   Σ_h = diag(sigma_h_inv2)       (eq. 4)
//   μ(p)  = Σ_i f(p, p^i) R^i / Σ_i f(p, p^i)                                       (eq. 3)
//   c(p)  = max_i f(p, p^i)                                                          (eq. 5)
//   σ²(p) = γ (1 − N/U_N)² (1 − c(p))²                                               (eq. 6)
//
// Where the paper is silent: with an empty database, and wherever Σ_i f underflows to 0 (no entry
// near enough to say anything), μ = 1 — the paper's "every candidate's estimated reward is 1" for
// the empty database — and c = 0 (so σ² = γ (1 − N/U_N)²).
//
// Evaluate() and EvaluateSet() are allocation-free: the entries sit in fixed arrays of U_N rows
// made at construction, and the kernel sums run in blocks of candidates (prediction/
// kernel_ratio_sums.h, on R^i − R̄: μ within 2e-6 · max_i |R^i − R̄| of the exact
// sums, with R̄ the entries' mean reward; c and σ² to rounding).

#include <Eigen/Core>
#include <array>
#include <string>
#include <vector>

#include "common/serialize.h"
#include "prediction/striking_points.h"

namespace ttbot::prediction {

struct StrikingDatabaseConfig {
  int capacity = 100;                                           ///< U_N
  Eigen::Vector3d sigma_h_inv2 = Eigen::Vector3d::Constant(100.0);  ///< Σ_h diagonal [1/m²]: 10 cm kernel width per axis
  double gamma = 0.25;                                          ///< γ of eq. (6) (the paper: > 0; 0 = no exploration, an ablation)

  /// Throws std::invalid_argument naming the field.
  void Check() const;
};

/// The config file's form (strike.striking): the database's U_N, Σ_h and γ.
struct StrikingSelectorConfig {
  int capacity = 100;                                    ///< U_N (the paper's experiment)
  std::array<double, 3> sigma_h_inv2 = {100.0, 100.0, 100.0};  ///< Σ_h diagonal [1/m²] (the paper gives none)
  double gamma = 0.25;                                   ///< γ of eq. (6) (the paper gives none)

  StrikingDatabaseConfig Database() const {
    StrikingDatabaseConfig c;
    c.capacity = capacity;
    c.sigma_h_inv2 = Eigen::Vector3d(sigma_h_inv2[0], sigma_h_inv2[1], sigma_h_inv2[2]);
    c.gamma = gamma;
    return c;
  }

  template <class A> void Serialize(A* a) {
    using common::Limits;
    a->Visit("capacity", &capacity, "U_N: most entries of the striking-point database", Limits::Range(1, 10000));
    a->Visit("sigma_h_inv2", &sigma_h_inv2,
             "diagonal of Sigma_h, the kernel's precision on the striking position (eq. 4) [1/m^2]",
             Limits::Range(1e-3, 1e6));
    a->Visit("gamma", &gamma, "gamma of eq. (6): the draw's variance scale (0: no exploration, an ablation)",
             Limits::Range(0.0, 100.0));
  }
};

struct StrikingEntry {
  Eigen::Vector3d pos = Eigen::Vector3d::Zero();  ///< p^i [m]
  double reward = 0.0;                            ///< R^i
};

struct StrikingEstimate {
  double mu = 1.0;          ///< eq. (3)
  double confidence = 0.0;  ///< c, eq. (5)
  double var = 0.0;         ///< σ², eq. (6)
};

class StrikingDatabase {
 public:
  explicit StrikingDatabase(const StrikingDatabaseConfig& config = {});

  /// Replaces the entries; false (entries unchanged, `*reason` set) for more than U_N entries or a
  /// non-finite position or reward. Allocation-free (the arrays hold U_N rows).
  bool Set(const std::vector<StrikingEntry>& entries, std::string* reason);
  void Clear() { n_ = 0; }

  /// Eqs. (3), (5), (6) at position p. Allocation-free.
  StrikingEstimate Evaluate(const Eigen::Vector3d& p) const;
  /// The same at every h of `set` (out[j] for set.points[j], j < set.size), in one batch: the
  /// selector's call. Allocation-free.
  void EvaluateSet(const StrikingPointSet& set, StrikingEstimate* out) const;
  /// Eq. (4) between two positions.
  double Kernel(const Eigen::Vector3d& a, const Eigen::Vector3d& b) const;

  int size() const { return n_; }
  int capacity() const { return config_.capacity; }
  const StrikingDatabaseConfig& config() const { return config_; }
  StrikingEntry entry(int i) const;

 private:
  // Eqs. (3), (5), (6) at the m ≤ |H| queries already scaled into qx_, qy_, qz_.
  void EvaluateScaled(int m, StrikingEstimate* out) const;
  using Batch = std::array<double, StrikingPointSet::kCapacity>;

  StrikingDatabaseConfig config_;
  Eigen::Array3d scale_;                         // sqrt(Σ_h / 2): the kernel is exp(−|scale ∘ (p − p^i)|²)
  Eigen::Array<double, Eigen::Dynamic, 3> pos_;  // U_N rows; the first n_ in use
  Eigen::Array<double, Eigen::Dynamic, 3> scaled_;  // scale ∘ p^i, column-major: one array per axis
  Eigen::ArrayXd reward_;
  Eigen::ArrayXd centered_reward_;  // R^i − reward_mean_, what the kernel sums weigh
  double reward_mean_ = 0.0;        // R̄ over the n_ entries
  // Scratch of a query batch (at most one H): scaled queries, the sums' g, mu and log max.
  mutable Batch qx_, qy_, qz_, mu_, log_max_;
  mutable std::vector<double> kernel_scratch_;
  int n_ = 0;
};

}  // namespace ttbot::prediction
