#pragma once
// exp(x) of an array of x ≤ 0, in place: the striking-point kernels (eq. 4), 25 600 of them per
// selection (|H| = 256 candidates × N = 100 entries), where the scalar std::exp costs ~8 ns each.
//
// Cody–Waite range reduction x = n ln 2 + r, |r| ≤ ln 2 / 2, a degree-12 Taylor polynomial of e^r
// (truncation < 1.7e-16 relative), and 2^n put together from its bits: a loop without branches or
// calls, which the compiler vectorises. It is built three times (GCC target_clones): for
// x86-64-v4 (AVX-512), x86-64-v3 (AVX2, FMA) and the baseline, chosen once at load time by the CPU
// it runs on (so results may differ in the last bit between CPU kinds: FMA contraction).
// Accuracy: within 2 ulp of std::exp for x ∈ [−708, 0] (tested); below −708 the result is 0
// (std::exp's values there are < 3.3e-308: no kernel sum can feel them). x > 0 is clamped to 0.
// Allocation-free.

namespace ttbot::prediction {

void ExpNonPositive(double* x, int n);

/// f_i = exp(−½ Σ_k s_k (q_k − p_ik)²), i < n, the entries' coordinates in px, py, pz (the kernel
/// of eq. 4 with Σ = diag(s)): the same exp, fused with the quadratic form.
void GaussianKernel(const double* px, const double* py, const double* pz, int n, const double* q, const double* s,
                    double* f);

}  // namespace ttbot::prediction
