// AVX-512 transcendental and loss kernels: kernels/math.hpp instantiated with VecF16. Bitwise equal
// to kernels/ref/math.cpp (tests/kernels/test_math_kernels.cpp checks it).
#include "kernels/math.hpp"

#include <cstddef>

#include "kernels/detail/parts.hpp"

namespace csro::kernels::detail {

void tanh_avx512(std::size_t count, const float* x, float* y) noexcept {
  simd::tanh_map<simd::VecF16>(count, x, y);
}

constinit const MathKernels math_avx512 = simd::math_table<simd::VecF16, tanh_avx512>();

}  // namespace csro::kernels::detail
