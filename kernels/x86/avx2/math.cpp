// AVX2+FMA transcendental and loss kernels: kernels/math.hpp instantiated with VecF8. Bitwise equal
// to kernels/ref/math.cpp (tests/kernels/test_math_kernels.cpp checks it).
#include "kernels/math.hpp"

#include <cstddef>

#include "kernels/detail/parts.hpp"

namespace csro::kernels::detail {

void tanh_avx2(std::size_t count, const float* x, float* y) noexcept {
  simd::tanh_map<simd::VecF8>(count, x, y);
}

constinit const MathKernels math_avx2 = simd::math_table<simd::VecF8, tanh_avx2>();

}  // namespace csro::kernels::detail
