#include "bench_machine.hpp"

#include <immintrin.h>
#include <omp.h>

#include <algorithm>
#include <chrono>
#include <vector>

namespace sphlab::bench {
namespace {

double now() { return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count(); }

/// Flops of `iterations` rounds of 12 independent vector FMA chains (enough to cover the FMA
/// latency times the FMA units); returns flop/s of the calling thread.
double fma_rate(long iterations) {
#if defined(__AVX2__) && defined(__FMA__)
  constexpr int kChains = 12, kLanes = 4;
  __m256d acc[kChains];
  for (int c = 0; c < kChains; ++c) acc[c] = _mm256_set1_pd(1.0 + 1e-3 * c);
  const __m256d a = _mm256_set1_pd(0.999999), b = _mm256_set1_pd(1e-7);
  const double start = now();
  for (long k = 0; k < iterations; ++k)
    for (int c = 0; c < kChains; ++c) acc[c] = _mm256_fmadd_pd(acc[c], a, b);
  const double seconds = now() - start;
  double sink = 0;
  for (int c = 0; c < kChains; ++c) sink += _mm256_cvtsd_f64(acc[c]);
  volatile double keep = sink;
  (void)keep;
  return 2.0 * kLanes * kChains * static_cast<double>(iterations) / seconds;
#else
  constexpr int kChains = 12;
  double acc[kChains];
  for (int c = 0; c < kChains; ++c) acc[c] = 1.0 + 1e-3 * c;
  const double start = now();
  for (long k = 0; k < iterations; ++k)
    for (int c = 0; c < kChains; ++c) acc[c] = acc[c] * 0.999999 + 1e-7;
  const double seconds = now() - start;
  volatile double keep = acc[0];
  (void)keep;
  return 2.0 * kChains * static_cast<double>(iterations) / seconds;
#endif
}

/// Bytes/s of the triad a = b + s c over n doubles per array (24 bytes per element counted,
/// as STREAM does), on the threads of the enclosing team.
double triad_rate(std::vector<double>& a, const std::vector<double>& b, const std::vector<double>& c, int threads) {
  const auto n = static_cast<std::ptrdiff_t>(a.size());
  double best = 0;
  for (int attempt = 0; attempt < 5; ++attempt) {
    const double start = now();
#pragma omp parallel for schedule(static) num_threads(threads)
    for (std::ptrdiff_t i = 0; i < n; ++i) a[i] = b[i] + 3.0 * c[i];
    best = std::max(best, 24.0 * static_cast<double>(n) / (now() - start));
  }
  return best;
}

}  // namespace

MachineLimits measure_machine_limits() {
  MachineLimits limits;
  const int all = omp_get_num_procs();
  constexpr long kIterations = 100'000'000;
  for (int attempt = 0; attempt < 3; ++attempt) {
    limits.peak_flops_1_thread = std::max(limits.peak_flops_1_thread, fma_rate(kIterations));
    double total = 0;
#pragma omp parallel num_threads(all) reduction(+ : total)
    total += fma_rate(kIterations);
    limits.peak_flops_all_threads = std::max(limits.peak_flops_all_threads, total);
  }
  constexpr std::size_t kElements = 16 << 20;  // 128 MiB per array
  std::vector<double> a(kElements, 0.0), b(kElements, 1.0), c(kElements, 2.0);
  limits.bandwidth_1_thread = triad_rate(a, b, c, 1);
  limits.bandwidth_all_threads = triad_rate(a, b, c, all);
  return limits;
}

}  // namespace sphlab::bench
