// AVX-512 chains: 12 independent zmm accumulators; and the AVX-512 read floor.
#include <cstddef>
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

// Reads n floats (n a multiple of 128) with 8 independent zmm sums: the fastest a kernel can
// stream a warm buffer, the floor of a batch-1 forward that must read every weight once.
float read_sum_avx512(const float* x, std::size_t n) noexcept {
  __m512 acc[8];
  for (__m512& a : acc) a = _mm512_setzero_ps();
  for (std::size_t i = 0; i < n; i += 128) {
#pragma GCC unroll 8
    for (int k = 0; k < 8; ++k) acc[k] = _mm512_add_ps(acc[k], _mm512_loadu_ps(x + i + 16 * k));
  }
  __m512 s = acc[0];
  for (int k = 1; k < 8; ++k) s = _mm512_add_ps(s, acc[k]);
  alignas(64) float out[16];
  _mm512_store_ps(out, s);
  return out[0] + out[15];
}

}  // namespace csro::perf
