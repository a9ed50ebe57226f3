// AVX2+FMA transcendental and loss kernels: kernels/math.hpp instantiated with VecF8. Bitwise equal
// to kernels/ref/math.cpp (tests/kernels/test_math_kernels.cpp checks it).
#include "kernels/math.hpp"

#include <cstddef>
#include <cstdint>

#include "kernels/detail/parts.hpp"

namespace csro::kernels::detail {
namespace {

using V = simd::VecF8;

void exp_avx2(std::size_t count, const float* x, float* y) {
  simd::map1<V>(count, x, y, [](V v) noexcept { return simd::exp_v(v); });
}
void log_avx2(std::size_t count, const float* x, float* y) {
  simd::map1<V>(count, x, y, [](V v) noexcept { return simd::log_v(v); });
}
void softplus_avx2(std::size_t count, const float* x, float* y) {
  simd::map1<V>(count, x, y, [](V v) noexcept { return simd::softplus_v(v); });
}
void log_sigmoid_avx2(std::size_t count, const float* x, float* y) {
  simd::map1<V>(count, x, y, [](V v) noexcept { return simd::log_sigmoid_v(v); });
}
void sigmoid_avx2(std::size_t count, const float* x, float* y) {
  simd::map1<V>(count, x, y, [](V v) noexcept { return simd::sigmoid_v(v); });
}

}  // namespace

void tanh_avx2(std::size_t count, const float* x, float* y) noexcept {
  simd::map1<V>(count, x, y, [](V v) noexcept { return simd::tanh_v(v); });
}

constinit const MathKernels math_avx2{
    .exp = exp_avx2,
    .log = log_avx2,
    .tanh = tanh_avx2,
    .softplus = softplus_avx2,
    .log_sigmoid = log_sigmoid_avx2,
    .sigmoid = sigmoid_avx2,
    .tanh_gaussian_forward = simd::loss::tanh_gaussian_forward<V>,
    .tanh_gaussian_backward = simd::loss::tanh_gaussian_backward<V>,
    .gaussian_nll_forward = simd::loss::gaussian_nll_forward<V>,
    .gaussian_nll_backward = simd::loss::gaussian_nll_backward<V>,
    .club_terms = simd::loss::club_terms<V>,
    .focal_loss = simd::loss::focal_loss<V>,
};

}  // namespace csro::kernels::detail
