#pragma once
// exp(x) of an array of x ≤ 0, in place, in double precision: the striking database's confidences
// c = e^{max g} (eq. 5), one per candidate h ∈ H (|H| up to 256 per selection), where the scalar
// std::exp costs ~8 ns each. (The kernel ratios of eq. 3 have their own single-precision exp,
// prediction/kernel_ratio_sums.h.)
//
// Cody–Waite range reduction x = n ln 2 + r, |r| ≤ ln 2 / 2, a degree-12 Taylor polynomial of e^r
// (truncation < 1.7e-16 relative), and 2^n put together from its bits: a loop without branches or
// calls, which the compiler vectorises. It is built three times (GCC target_clones): for
// x86-64-v4 (AVX-512), x86-64-v3 (AVX2, FMA) and the baseline, chosen once at load time by the CPU
// it runs on (so results may differ in the last bit between CPU kinds: FMA contraction).
// Accuracy: within 2 ulp of std::exp for x ∈ [−708, 0] (tested); below −708 the result is 0
// (std::exp's values there are < 3.3e-308: a confidence that small acts as 0). x > 0 is clamped to 0.
// Allocation-free.

namespace ttbot::prediction {

void ExpNonPositive(double* x, int n);

}  // namespace ttbot::prediction
