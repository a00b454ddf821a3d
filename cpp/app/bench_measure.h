#pragma once
// The measuring method of ttbot-bench (its header comment, cpp/app/ttbot_bench_main.cc): warm-up,
// call or batch timing, quantiles, throughput. Shared by the bench's stage files.

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <string>
#include <type_traits>
#include <vector>

#include "rt/clock.h"

namespace ttbot::bench {

using rt::MonotonicNowNs;

/// Keeps the compiler from discarding a result that nothing else reads.
template <class T>
inline void DoNotOptimize(const T& value) {
  asm volatile("" : : "r,m"(value) : "memory");
}

struct NoPrepare {
  void operator()() const {}
};

/// One benchmark's figures; per-call times in µs. NaN prints as null (not measured).
struct Result {
  std::string name;
  std::string unit = "us";
  std::string timing;  // "call" or "batch B"
  int64_t n = 0;       // calls (timer: wake-ups)
  double mean = NAN, p50 = NAN, p99 = NAN, max = NAN, throughput = NAN;
  std::string extra_json;  // further fields, `"key": value` pairs joined by ", "
  std::string note;        // for the human table
};

inline std::string Num(double v) {
  if (!std::isfinite(v)) return "null";
  char b[32];
  std::snprintf(b, sizeof(b), "%.6g", v);
  return b;
}

/// Nearest-rank quantile of sorted values.
inline double Quantile(const std::vector<double>& sorted, double q) {
  const auto rank = static_cast<std::size_t>(std::ceil(q * static_cast<double>(sorted.size())));
  return sorted[std::min(sorted.size() - 1, rank > 0 ? rank - 1 : 0)];
}

inline void Summarize(std::vector<double> ns, Result* r) {
  std::sort(ns.begin(), ns.end());
  double sum = 0;
  for (double v : ns) sum += v;
  r->mean = sum / static_cast<double>(ns.size()) * 1e-3;
  r->p50 = Quantile(ns, 0.50) * 1e-3;
  r->p99 = Quantile(ns, 0.99) * 1e-3;
  r->max = ns.back() * 1e-3;
}

/// The method of the header comment. `max_batch` bounds B (e.g. below a queue's capacity).
template <class Call, class Prepare = NoPrepare>
Result Measure(const std::string& name, double seconds, Call&& call, Prepare&& prepare = NoPrepare{},
               int max_batch = 4096) {
  constexpr bool kHasPrepare = !std::is_same_v<std::decay_t<Prepare>, NoPrepare>;
  // The median, not the mean, of the warm-up decides: one preemption must not change the unit.
  std::vector<double> warm;
  warm.reserve(1 << 16);
  const int64_t w_end = MonotonicNowNs() + static_cast<int64_t>(std::max(0.05, 0.1 * seconds) * 1e9);
  while ((MonotonicNowNs() < w_end || warm.size() < 100) && warm.size() < warm.capacity()) {
    prepare();
    const int64_t t0 = MonotonicNowNs();
    call();
    warm.push_back(static_cast<double>(MonotonicNowNs() - t0));
  }
  std::nth_element(warm.begin(), warm.begin() + warm.size() / 2, warm.end());
  const double est_ns = std::max(1.0, warm[warm.size() / 2]);
  const int batch = est_ns >= 1000 ? 1 : std::clamp(static_cast<int>(std::ceil(1e4 / est_ns)), 2, max_batch);

  std::vector<double> samples;
  samples.reserve(static_cast<std::size_t>(1.5 * seconds * 1e9 / (est_ns * batch)) + 1024);
  int64_t prepare_ns = 0;
  const int64_t start = MonotonicNowNs(), end = start + static_cast<int64_t>(seconds * 1e9);
  int64_t last = start;
  while (last < end && samples.size() < samples.capacity()) {
    if constexpr (kHasPrepare) {
      const int64_t p0 = MonotonicNowNs();
      prepare();
      prepare_ns += MonotonicNowNs() - p0;
    }
    const int64_t t0 = MonotonicNowNs();
    for (int k = 0; k < batch; ++k) call();
    last = MonotonicNowNs();
    samples.push_back(static_cast<double>(last - t0) / batch);
  }
  Result r;
  r.name = name;
  r.timing = batch == 1 ? "call" : "batch " + std::to_string(batch);
  r.n = static_cast<int64_t>(samples.size()) * batch;
  r.throughput = static_cast<double>(r.n) / ((last - start - prepare_ns) * 1e-9);
  Summarize(std::move(samples), &r);
  return r;
}

}  // namespace ttbot::bench
