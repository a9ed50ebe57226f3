// Internal: what each variant's TUs export. A variant's kernels live in two TUs (dense layers +
// Adam; elementwise math + losses), and each exports its part of the table as constant data
// (`constinit`, so it is laid out by the compiler and no code runs to fill it). dispatch.cpp,
// compiled without ISA flags, copies the parts into one KernelTable per variant, so nothing
// compiled with -mavx2 or -mavx512* runs before dispatch has checked the CPU for that ISA.
// The build enforces this (check_isa_objects.cmake, kernels/README.md "Run-time dispatch").
#pragma once

#include <cstddef>

#include "kernels/kernels.hpp"

namespace csro::kernels::detail {

extern const DenseKernels dense_ref;
extern const MathKernels math_ref;
// elementwise tanh of each variant (kernels/*/math.cpp), also used by its gemm epilogue
void tanh_ref(std::size_t count, const float* x, float* y) noexcept;
#if defined(CSRO_HAVE_AVX2)
extern const DenseKernels dense_avx2;
extern const MathKernels math_avx2;
void tanh_avx2(std::size_t count, const float* x, float* y) noexcept;
#endif
#if defined(CSRO_HAVE_AVX512)
extern const DenseKernels dense_avx512;
extern const MathKernels math_avx512;
void tanh_avx512(std::size_t count, const float* x, float* y) noexcept;
#endif

}  // namespace csro::kernels::detail
