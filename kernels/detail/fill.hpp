// Internal: each variant's kernels are spread over a few TUs (dense/optimizer and math/losses);
// each TU fills its part of that variant's table. dispatch.cpp builds the tables once.
#pragma once

#include "kernels/kernels.hpp"

namespace csro::kernels::detail {

void fill_dense_ref(KernelTable& t);
void fill_math_ref(KernelTable& t);
#if defined(CSRO_HAVE_AVX2)
void fill_dense_avx2(KernelTable& t);
void fill_math_avx2(KernelTable& t);
#endif
#if defined(CSRO_HAVE_AVX512)
void fill_dense_avx512(KernelTable& t);
void fill_math_avx512(KernelTable& t);
#endif

}  // namespace csro::kernels::detail
