#pragma once
// The dense products of one GP target query (prediction/gp_target_predictor.h), written as plain
// loops over column-major arrays and built for the CPU they run on: GCC target_clones for
// x86-64-v4 (AVX-512), x86-64-v3 (AVX2, FMA) and the baseline, chosen once at load time. The rest
// of ttbot is built for the baseline (SSE2, no FMA), where these ~45 000 multiply-adds took most
// of a query's time; Eigen picks its packet width from the compile flags, so it cannot be
// dispatched per CPU without building it twice (an ODR hazard).
//
// The reductions (dot products) are summed in vector lanes, so results differ from a sequential
// sum in the last bits (~1e-16 relative); the predictor's 1e-9 agreement with Python is unaffected.
// Matrices are column-major with leading dimension ld (Eigen's default layout); outputs do not
// overlap inputs. Allocation-free.

namespace ttbot::prediction::gp_kernels {

/// out[i] = s2 exp(-sum_k ((P(i, k) - x[k]) w[k])^2 / 2) for the n rows of P (n x d), w the
/// inverse length scales: the squared distances one input at a time, then prediction/kernel_exp.h.
void SquaredExponential(const double* P, int ld, int n, int d, const double* x, const double* w, double s2,
                        double* out);

/// out[i] = sum_k ((P(i, k) - x[k]) w[k])^2 for the n rows of P (n x d).
void WeightedSquaredDistances(const double* P, int ld, int n, int d, const double* x, const double* w, double* out);

/// y = U^T x for the n x n upper triangle of U (its strict lower part is not read): with U = L^T,
/// the lower-triangular product L x as dot products down U's columns.
void UpperTransposeTimes(const double* U, int ld, int n, const double* x, double* y);

/// y -= A x, A m x n (x has n entries, y m).
void SubtractTimes(const double* A, int ld, int m, int n, const double* x, double* y);

/// y -= A^T x, A m x n (x has m entries, y n).
void SubtractTransposeTimes(const double* A, int ld, int m, int n, const double* x, double* y);

/// y = S x for a symmetric n x n S, from its upper triangle (the strict lower part is not read).
void SymmetricTimes(const double* S, int ld, int n, const double* x, double* y);

/// x^T S x for a symmetric n x n S, from its upper triangle; work holds n doubles.
double SymmetricQuadratic(const double* S, int ld, int n, const double* x, double* work);

/// a^T b over n entries.
double Dot(const double* a, const double* b, int n);

}  // namespace ttbot::prediction::gp_kernels
