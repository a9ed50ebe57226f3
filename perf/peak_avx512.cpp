// AVX-512 chains: 12 independent zmm accumulators.
#include <immintrin.h>

#include "perf/peak.hpp"

namespace csro::perf {

float fma_chains_avx512(std::int64_t iters) noexcept {
  __m512 acc[kPeakChains];
  for (int k = 0; k < kPeakChains; ++k)
    acc[k] = _mm512_set1_ps(1.0f + 1e-3f * static_cast<float>(k));
  const __m512 m = _mm512_set1_ps(0.999999f), c = _mm512_set1_ps(1e-6f);
  for (std::int64_t i = 0; i < iters; ++i) {
#pragma GCC unroll 16
    for (int k = 0; k < kPeakChains; ++k) acc[k] = _mm512_fmadd_ps(acc[k], m, c);
  }
  __m512 s = acc[0];
  for (int k = 1; k < kPeakChains; ++k) s = _mm512_add_ps(s, acc[k]);
  // (a store, not _mm512_reduce_add_ps, which trips GCC 12's -Wuninitialized, PR 105593)
  alignas(64) float out[16];
  _mm512_store_ps(out, s);
  return out[0] + out[15];
}

}  // namespace csro::perf
