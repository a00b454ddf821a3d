#include "prediction/kernel_ratio_sums.h"

// The vector helpers below are always inlined inside one target's function: the ABI note GCC gives
// for passing wide vectors between functions of different targets does not apply.
#pragma GCC diagnostic ignored "-Wpsabi"

#include <cstddef>
#include <cstdint>
#include <cstring>
#include <stdexcept>
#include <string>
#include <utility>

namespace ttbot::prediction {
namespace {

constexpr int kMaxBlock = 16;  // 2 × 8 lanes
constexpr int kChunk = 16;     // entries summed in single precision before a double add
constexpr float kFloor = -87.0f;  // e^−87 ≈ 1.6e-38: expf stays normal above it

template <int L>
struct Vec {
  typedef double D __attribute__((vector_size(8 * L)));    // L doubles
  typedef D DU __attribute__((aligned(8)));                // the same in memory of any alignment
  typedef float H __attribute__((vector_size(4 * L)));     // L floats
  typedef float F __attribute__((vector_size(8 * L)));     // 2L floats
  typedef int32_t I __attribute__((vector_size(8 * L)));   // 2L ints
};

template <class H, class F, std::size_t... K>
__attribute__((always_inline)) inline F Join(H a, H b, std::index_sequence<K...>) {
  return __builtin_shufflevector(a, b, K...);
}
template <class F, class H, std::size_t... K>
__attribute__((always_inline)) inline H Half(F a, std::index_sequence<K...>) {
  return __builtin_shufflevector(a, a, K...);
}
template <std::size_t Offset, std::size_t... K>
constexpr std::index_sequence<(Offset + K)...> Shift(std::index_sequence<K...>) {
  return {};
}

// e^x for x ∈ [kFloor, 0]: x = k ln 2 + r with ln 2 in two parts (k ln2_hi exact), |r| ≤ ln 2 / 2,
// e^r by a degree-7 Taylor polynomial (truncation < 6e-9 relative), 2^k from its exponent bits.
template <int L>
__attribute__((always_inline)) inline typename Vec<L>::F ExpFloat(typename Vec<L>::F x) {
  using F = typename Vec<L>::F;
  using I = typename Vec<L>::I;
  const F t = x * 1.44269504f + 12582912.0f;  // + 1.5 · 2^23 rounds to an integer k
  const F k = t - 12582912.0f;
  const I k_int = (I)t - 0x4B400000;
  const F r = (x - k * 0.693359375f) - k * -2.12194440e-4f;
  F p = r * (1.0f / 5040.0f) + 1.0f / 720.0f;
  p = p * r + 1.0f / 120.0f;
  p = p * r + 1.0f / 24.0f;
  p = p * r + 1.0f / 6.0f;
  p = p * r + 0.5f;
  p = p * r + 1.0f;
  p = p * r + 1.0f;
  return p * (F)((k_int + 127) << 23);
}

template <class V>
__attribute__((always_inline)) inline V Load(const double* p) {
  V v;
  std::memcpy(&v, p, sizeof v);
  return v;
}

// One block of 2L queries against every entry: pass 1 keeps g in `scratch` and its max, pass 2
// sums the ratios.
template <int L>
__attribute__((always_inline)) inline void Block(const KernelEntries& e, const double* qx, const double* qy,
                                                 const double* qz, double* scratch, double* mu, double* log_max) {
  using D = typename Vec<L>::D;
  using H = typename Vec<L>::H;
  using F = typename Vec<L>::F;
  using DU = typename Vec<L>::DU;
  const D x0 = Load<D>(qx), x1 = Load<D>(qx + L), y0 = Load<D>(qy), y1 = Load<D>(qy + L), z0 = Load<D>(qz),
          z1 = Load<D>(qz + L);
  DU* g = reinterpret_cast<DU*>(scratch);
  D max0 = D{} - 1e300, max1 = max0;
  for (int i = 0; i < e.n; ++i) {
    const double vx = e.ux[i], vy = e.uy[i], vz = e.uz[i];
    D dx = x0 - vx, dy = y0 - vy, dz = z0 - vz;
    const D g0 = -(dx * dx + dy * dy + dz * dz);
    dx = x1 - vx;
    dy = y1 - vy;
    dz = z1 - vz;
    const D g1 = -(dx * dx + dy * dy + dz * dz);
    g[2 * i] = g0;
    g[2 * i + 1] = g1;
    max0 = max0 > g0 ? max0 : g0;
    max1 = max1 > g1 ? max1 : g1;
  }
  constexpr auto kAll = std::make_index_sequence<2 * L>{};
  constexpr auto kLow = std::make_index_sequence<L>{};
  constexpr auto kHigh = Shift<L>(std::make_index_sequence<L>{});
  const F floor = F{} + kFloor;
  D sum0 = D{}, sum1 = D{}, weighted0 = D{}, weighted1 = D{};
  for (int i0 = 0; i0 < e.n; i0 += kChunk) {
    const int i1 = i0 + kChunk < e.n ? i0 + kChunk : e.n;
    F sum = F{}, weighted = F{};
    for (int i = i0; i < i1; ++i) {
      F x = Join<H, F>(__builtin_convertvector(g[2 * i] - max0, H), __builtin_convertvector(g[2 * i + 1] - max1, H),
                       kAll);
      const auto below = x < floor;
      const F ratio = below ? F{} : ExpFloat<L>(below ? floor : x);
      sum += ratio;
      weighted += ratio * static_cast<float>(e.reward[i]);
    }
    sum0 += __builtin_convertvector((Half<F, H>(sum, kLow)), D);
    sum1 += __builtin_convertvector((Half<F, H>(sum, kHigh)), D);
    weighted0 += __builtin_convertvector((Half<F, H>(weighted, kLow)), D);
    weighted1 += __builtin_convertvector((Half<F, H>(weighted, kHigh)), D);
  }
  const D mu0 = weighted0 / sum0, mu1 = weighted1 / sum1;
  std::memcpy(mu, &mu0, sizeof mu0);
  std::memcpy(mu + L, &mu1, sizeof mu1);
  std::memcpy(log_max, &max0, sizeof max0);
  std::memcpy(log_max + L, &max1, sizeof max1);
}

// All queries: full blocks in place, the last partial one through padded copies (padding repeats
// the last query; its results are dropped).
template <int L>
__attribute__((always_inline)) inline void AllBlocks(const KernelEntries& e, const double* qx, const double* qy,
                                                     const double* qz, int m, double* scratch, double* mu,
                                                     double* log_max) {
  constexpr int kBlock = 2 * L;
  int j = 0;
  for (; j + kBlock <= m; j += kBlock) Block<L>(e, qx + j, qy + j, qz + j, scratch, mu + j, log_max + j);
  if (j == m) return;
  double px[kBlock], py[kBlock], pz[kBlock], pmu[kBlock], pmax[kBlock];
  for (int k = 0; k < kBlock; ++k) {
    const int src = j + k < m ? j + k : m - 1;
    px[k] = qx[src];
    py[k] = qy[src];
    pz[k] = qz[src];
  }
  Block<L>(e, px, py, pz, scratch, pmu, pmax);
  for (int k = 0; j + k < m; ++k) {
    mu[j + k] = pmu[k];
    log_max[j + k] = pmax[k];
  }
}

using BlocksFn = void (*)(const KernelEntries&, const double*, const double*, const double*, int, double*, double*,
                          double*);

// GCC on x86-64 builds each lane count for the CPU level it needs; other builds have 4 portable
// lanes only.
#if defined(__x86_64__) && defined(__GNUC__) && !defined(__clang__)
#define TTBOT_KERNEL_X86_LEVELS 1
#define TTBOT_KERNEL_AVX2 __attribute__((target("arch=x86-64-v3")))
#else
#define TTBOT_KERNEL_AVX2
#endif

TTBOT_KERNEL_AVX2 void Blocks4(const KernelEntries& e, const double* qx, const double* qy, const double* qz, int m,
                               double* s, double* mu, double* lm) {
  AllBlocks<4>(e, qx, qy, qz, m, s, mu, lm);
}
#ifdef TTBOT_KERNEL_X86_LEVELS
__attribute__((target("arch=x86-64-v4"))) void Blocks8(const KernelEntries& e, const double* qx, const double* qy,
                                                         const double* qz, int m, double* s, double* mu, double* lm) {
  AllBlocks<8>(e, qx, qy, qz, m, s, mu, lm);
}
void Blocks2(const KernelEntries& e, const double* qx, const double* qy, const double* qz, int m, double* s,
             double* mu, double* lm) {
  AllBlocks<2>(e, qx, qy, qz, m, s, mu, lm);
}
#endif

BlocksFn For(int lanes) {
#ifdef TTBOT_KERNEL_X86_LEVELS
  if (lanes == 8 && __builtin_cpu_supports("x86-64-v4")) return Blocks8;
  if (lanes == 4 && __builtin_cpu_supports("x86-64-v3")) return Blocks4;
  if (lanes == 2) return Blocks2;
#else
  if (lanes == 4) return Blocks4;
#endif
  return nullptr;
}

int PickLanes() {
  for (int lanes : {8, 4, 2})
    if (For(lanes)) return lanes;
  return 0;
}

}  // namespace

static_assert(KernelScratchSize(1) == kMaxBlock, "scratch: 2 × 8 doubles of g per entry");

bool KernelLanesSupported(int lanes) { return lanes == 0 || For(lanes) != nullptr; }

int KernelLanesDefault() {
  static const int lanes = PickLanes();
  return lanes;
}

void KernelRatioSums(const KernelEntries& entries, const double* qx, const double* qy, const double* qz, int m,
                     double* scratch, double* mu, double* log_max, int lanes) {
  static const BlocksFn fastest = For(KernelLanesDefault());
  const BlocksFn fn = lanes == 0 ? fastest : For(lanes);
  if (fn == nullptr) throw std::invalid_argument("KernelRatioSums: " + std::to_string(lanes) + " lanes not supported here");
  if (entries.n < 1) throw std::invalid_argument("KernelRatioSums: no entries");
  if (m > 0) fn(entries, qx, qy, qz, m, scratch, mu, log_max);
}

}  // namespace ttbot::prediction
