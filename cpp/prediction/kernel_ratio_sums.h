#pragma once
// The striking database's kernel sums (eqs. 3 and 5 of the striking-point paper; ALGORITHMS.md
// part B) for a batch of query points: at |H| = 256 candidates × N = 100 entries a selection
// needs 25 600 kernel values, and this is where its time goes.
//
// The coordinates come scaled, u = sqrt(s/2) ∘ p with s the diagonal of Σ_h, so that the log of
// eq. (4)'s kernel is g_ij = −|u_j − v_i|². For each query j it returns, in double precision,
//
//   log_max[j] = max_i g_ij                      (the log of eq. 5's confidence c)
//   mu[j]      = Σ_i e^{g_ij − log_max[j]} R_i / Σ_i e^{g_ij − log_max[j]}   (eq. 3: the
//                common factor e^{log_max} cancels, so no kernel value underflows here)
//
// Why it is fast, and what that costs:
// - The ratios e^{g − log_max} are computed in single precision (Cody–Waite reduction and a
//   degree-7 Taylor polynomial, within ~2 ulp of expf on [−87, 0]; ratios below e^{−87} ≈ 1.6e-38
//   are 0) and summed in single precision over chunks of 16 entries, which are then added in
//   double. The g and the max stay in double, so log_max is exact to rounding. mu carries the
//   ratios' rounding (2 ulp, plus that of their argument g − log_max in float) and the chunk
//   sums': within 2e-6 · max_i |R_i| on every database tested (N up to 10 000, against long
//   double; kernel_ratio_sums_test.cc), about 2e-7 typically. Rewards are measured to ~1e-2
//   (striking_reward.h): the draw of eq. (2) cannot feel this.
// - Queries run in blocks of 2L lanes (L doubles per vector: 8 with AVX-512, 4 with AVX2, 2
//   otherwise), entries one at a time, so no horizontal sums are needed. The lane count is chosen
//   once by the CPU it runs on (GCC on x86-64; other builds use 4 lanes of portable vectors).
//   Lane counts differ only in rounding (~1e-7 of mu), so results may differ by that much
//   between CPU kinds; on one machine they are deterministic.
// Allocation-free.

namespace ttbot::prediction {

struct KernelEntries {
  const double* ux = nullptr;  ///< v_i, scaled as the queries are
  const double* uy = nullptr;
  const double* uz = nullptr;
  const double* reward = nullptr;  ///< R_i (finite)
  int n = 0;                       ///< ≥ 1
};

/// Doubles of `scratch` KernelRatioSums needs for n entries.
constexpr int KernelScratchSize(int n) { return 2 * 8 * n; }

/// See the file comment. q{x,y,z} hold m ≥ 0 scaled query coordinates; mu and log_max get m
/// values. `lanes` 0 picks the fastest this CPU has; 2, 4 or 8 forces one (for tests; see
/// KernelLanesSupported). Throws std::invalid_argument for lanes this build or CPU lacks, and for
/// n < 1 (the database answers an empty D itself).
void KernelRatioSums(const KernelEntries& entries, const double* qx, const double* qy, const double* qz, int m,
                     double* scratch, double* mu, double* log_max, int lanes = 0);

/// Whether this build and CPU can run KernelRatioSums with `lanes`; 0 gives the lanes it picks.
bool KernelLanesSupported(int lanes);
int KernelLanesDefault();

}  // namespace ttbot::prediction
