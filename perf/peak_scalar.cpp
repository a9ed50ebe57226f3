// Scalar FMA chains, compiled like kernels/ref (no ISA flags): std::fma is what ref can use; and
// the scalar read floor.
#include <cmath>
#include <cstddef>

#include "perf/peak.hpp"

namespace csro::perf {

float fma_chains_scalar(std::int64_t iters) noexcept {
  float acc[kPeakChains];
  for (int k = 0; k < kPeakChains; ++k) acc[k] = 1.0f + 1e-3f * static_cast<float>(k);
  // x -> x*m + c converges to 1: no overflow, no denormals, however long it runs
  // (m and c come through volatile: with constants GCC folds the whole loop away)
  volatile float vm = 0.999999f, vc = 1e-6f;
  const float m = vm, c = vc;
  for (std::int64_t i = 0; i < iters; ++i) {
#pragma GCC unroll 16
    for (int k = 0; k < kPeakChains; ++k) acc[k] = std::fma(acc[k], m, c);
  }
  float s = 0.0f;
  for (int k = 0; k < kPeakChains; ++k) s += acc[k];
  return s;
}

// Reads n floats with 8 independent sums, compiled like kernels/ref: the ref variant's read floor.
float read_sum_scalar(const float* x, std::size_t n) noexcept {
  float acc[8] = {};
  for (std::size_t i = 0; i < n; i += 8) {
#pragma GCC unroll 8
    for (int k = 0; k < 8; ++k) acc[k] += x[i + k];
  }
  float s = 0.0f;
  for (float a : acc) s += a;
  return s;
}

}  // namespace csro::perf
