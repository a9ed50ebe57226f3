// AVX2+FMA chains: 12 independent ymm accumulators (of 16 registers); and the AVX2 read floor.
#include <cstddef>
#include <immintrin.h>

#include "perf/peak.hpp"

namespace csro::perf {

float fma_chains_avx2(std::int64_t iters) noexcept {
  __m256 acc[kPeakChains];
  for (int k = 0; k < kPeakChains; ++k)
    acc[k] = _mm256_set1_ps(1.0f + 1e-3f * static_cast<float>(k));
  const __m256 m = _mm256_set1_ps(0.999999f), c = _mm256_set1_ps(1e-6f);
  for (std::int64_t i = 0; i < iters; ++i) {
#pragma GCC unroll 16
    for (int k = 0; k < kPeakChains; ++k) acc[k] = _mm256_fmadd_ps(acc[k], m, c);
  }
  __m256 s = acc[0];
  for (int k = 1; k < kPeakChains; ++k) s = _mm256_add_ps(s, acc[k]);
  alignas(32) float out[8];
  _mm256_store_ps(out, s);
  return out[0] + out[7];
}

// Reads n floats (n a multiple of 128) with 8 independent ymm sums, two loads per sum per pass:
// the fastest a kernel can stream a warm buffer (see peak.hpp, read floor).
float read_sum_avx2(const float* x, std::size_t n) noexcept {
  __m256 acc[8];
  for (__m256& a : acc) a = _mm256_setzero_ps();
  for (std::size_t i = 0; i < n; i += 128) {
#pragma GCC unroll 16
    for (int k = 0; k < 16; ++k)
      acc[k % 8] = _mm256_add_ps(acc[k % 8], _mm256_loadu_ps(x + i + 8 * k));
  }
  __m256 s = acc[0];
  for (int k = 1; k < 8; ++k) s = _mm256_add_ps(s, acc[k]);
  alignas(32) float out[8];
  _mm256_store_ps(out, s);
  return out[0] + out[7];
}

}  // namespace csro::perf
