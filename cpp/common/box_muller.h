#pragma once
// The Box–Muller transform of many uniform pairs at once, for Rng::Normals (common/random.h):
//
//   r = sqrt(−2 ln u1),  φ = 2π u2,  z1 = r cos φ,  z2 = r sin φ
//
// with the same expressions as Rng::Normal, but ln, sin and cos written here as branch-free
// polynomials so that the loop vectorises (std::log/sin/cos are calls, ~45 ns per pair; the
// striking selector draws 256 normals per selection at 200 Hz):
// - ln u: u = m 2^e with m ∈ [√½, √2), s = (m − 1)/(m + 1), ln m = 2 atanh s = 2 Σ_k s^{2k+1}/(2k+1)
//   (|s| ≤ 0.172: 12 terms reach 1e-17), e ln 2 with ln 2 in two parts;
// - sin, cos: φ = n π/2 + y with |y| ≤ π/4 (π/2 in two parts), Taylor series to y^17 / y^16,
//   then the quadrant's signs and swap.
// Each is within a few ulp of glibc's (tested), so z differs from Rng::Normal's by a few ulp (by
// ~1e-16 absolute where z is near 0). Built for AVX-512, AVX2 and the baseline (GCC
// target_clones), like prediction/kernel_exp.h. Allocation-free.

namespace ttbot::common {

/// z1[i] = r cos φ, z2[i] = r sin φ for u1[i] ∈ (0, 1], u2[i] ∈ [0, 1), i < n.
void BoxMuller(const double* u1, const double* u2, int n, double* z1, double* z2);

/// ln x for x ∈ (0, 1] (finite, positive, normal), for tests of the transform's parts.
double BoxMullerLog(double x);
/// sin and cos of φ ∈ [0, 2π], for tests.
void BoxMullerSinCos(double phi, double* s, double* c);

}  // namespace ttbot::common
