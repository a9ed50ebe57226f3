// AVX2+FMA chains: 12 independent ymm accumulators (of 16 registers).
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

}  // namespace csro::perf
