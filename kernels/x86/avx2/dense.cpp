// AVX2+FMA dense-layer and optimizer kernels: kernels/dense.hpp instantiated with VecF8 and the
// register blocking below. Bitwise equal to kernels/ref/dense.cpp whatever the blocking
// (tests/kernels/test_dense_kernels.cpp checks it).
#include "kernels/dense.hpp"

#include "kernels/detail/parts.hpp"

namespace csro::kernels::detail {
namespace {

// 6 rows x 2 ymm (16 columns): 12 accumulators + 2 B vectors + 1 broadcast of 16 registers;
// the N = 1 X^T path runs 12 chains (96 outputs) per pass. Measured (AVX2 forced, one thread,
// best of 40 round-robin samples; µs for the 64-row-chunk forward 64x256, K = 256, and the
// gemms with N > 1 of one Q-net step 46-256-256-256-1 at B = 256, "Q gemms"):
//   MR x NV   6x2    4x3    3x4    5x2    4x2    8x1    2x4
//   forward   73.0   74.7   78.8   78.4   85.3   95.6   169.3
//   Q gemms   1967   2038   2134   2109   2242   2476   5031
// 6 x 2 runs the forward at ~115 GFLOP/s, the AVX2 FMA peak here. 4 x 3 needs fewer loads per
// FMA, but 256 columns are no multiple of its 24, so every row block ends in a thinner tile.
using Shape = simd::dense::GemmShape<simd::VecF8, 16, 6, 2, 12, tanh_avx2>;

}  // namespace

constinit const DenseKernels dense_avx2 = simd::dense::table<Shape>();

}  // namespace csro::kernels::detail
