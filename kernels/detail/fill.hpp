// Internal: each variant's kernels are spread over a few TUs (dense/optimizer and math/losses);
// each TU fills its part of that variant's table. dispatch.cpp builds the tables once.
#pragma once

#include <cstddef>

#include "kernels/kernels.hpp"

namespace csro::kernels::detail {

void fill_dense_ref(KernelTable& t);
void fill_math_ref(KernelTable& t);
// elementwise tanh of each variant (kernels/*/math.cpp), also used by the gemm epilogue
void tanh_ref(std::size_t count, const float* x, float* y);
#if defined(CSRO_HAVE_AVX2)
void fill_dense_avx2(KernelTable& t);
void fill_math_avx2(KernelTable& t);
void tanh_avx2(std::size_t count, const float* x, float* y);
#endif
#if defined(CSRO_HAVE_AVX512)
void fill_dense_avx512(KernelTable& t);
void fill_math_avx512(KernelTable& t);
void tanh_avx512(std::size_t count, const float* x, float* y);
#endif

}  // namespace csro::kernels::detail
