// AVX-512 dense-layer and optimizer kernels: kernels/dense.hpp instantiated with VecF16 and the
// register blocking below. Bitwise equal to kernels/ref/dense.cpp whatever the blocking
// (tests/kernels/test_dense_kernels.cpp checks it).
#include "kernels/dense.hpp"

#include "kernels/detail/parts.hpp"

namespace csro::kernels::detail {
namespace {

// 6 rows x 4 zmm (64 columns): 24 accumulators + 4 B vectors + 1 broadcast of 32 registers;
// the N = 1 X^T path runs 16 chains (256 outputs) per pass
using Shape = simd::dense::GemmShape<simd::VecF16, 32, 6, 4, 16, tanh_avx512>;

}  // namespace

constinit const DenseKernels dense_avx512 = simd::dense::table<Shape>();

}  // namespace csro::kernels::detail
