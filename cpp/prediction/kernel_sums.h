#pragma once
// The reductions of the striking database's estimate (eqs. 3 and 5) over its N kernel values f:
// Σ f, max f and Σ f R, in one pass the compiler vectorises (GCC target_clones: x86-64-v3 and the
// baseline). The sums are reassociated (several partial sums, added at the end), so they differ
// from a left-to-right sum by rounding only (~1e-16 relative; CPUs of the two clone kinds may
// differ in the last bits). Allocation-free.

namespace ttbot::prediction {

struct KernelSumsResult {
  double sum = 0.0;       ///< Σ f
  double max = 0.0;       ///< max f (0 for n = 0)
  double weighted = 0.0;  ///< Σ f R
};

KernelSumsResult KernelSums(const double* f, const double* reward, int n);

}  // namespace ttbot::prediction
