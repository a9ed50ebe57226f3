// AVX-512 dense-layer and optimizer kernels: kernels/dense.hpp instantiated with VecF16 and the
// register blocking below. Bitwise equal to kernels/ref/dense.cpp whatever the blocking
// (tests/kernels/test_dense_kernels.cpp checks it).
#include "kernels/dense.hpp"

#include "kernels/detail/parts.hpp"

namespace csro::kernels::detail {
namespace {

// 6 rows x 4 zmm (64 columns): 24 accumulators + 4 B vectors + 1 broadcast of 32 registers;
// the N = 1 X^T path runs 16 chains (256 outputs) per pass. Measured against the other shapes
// of 24 accumulators (2026-12-22, AVX-512 EPYC, idle; csro_bench --quick, two rounds, µs, the
// CSRO step in ms at the point robot's paper shapes on 2 threads):
//   MR x NV             6x4     8x3     4x6     12x2
//   q_step_b256_t1      1183    1177    1278    1613
//   enc_step_n1024_t1   3398    3397    3940    5315
//   csro_step_point_t2  143.1   146.1   158.0   212.5
// 8 x 3 divides the 64-row chunks with no tail but runs 48-column panels, 256 = 5 x 48 + 16.
using Shape = simd::dense::GemmShape<simd::VecF16, 32, 6, 4, 16, tanh_avx512>;

}  // namespace

constinit const DenseKernels dense_avx512 = simd::dense::table<Shape>();

}  // namespace csro::kernels::detail
