// AVX2+FMA transcendental and loss kernels: kernels/math.hpp instantiated with VecF8. Bitwise equal
// to kernels/ref/math.cpp (tests/kernels/test_math_kernels.cpp checks it).
#include <cstddef>
#include <cstdint>

#include "kernels/detail/fill.hpp"
#include "kernels/math.hpp"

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

void tanh_avx2(std::size_t count, const float* x, float* y) {
  simd::map1<V>(count, x, y, [](V v) noexcept { return simd::tanh_v(v); });
}

void fill_math_avx2(KernelTable& t) {
  t.exp = exp_avx2;
  t.log = log_avx2;
  t.tanh = tanh_avx2;
  t.softplus = softplus_avx2;
  t.log_sigmoid = log_sigmoid_avx2;
  t.sigmoid = sigmoid_avx2;
  t.tanh_gaussian_forward = simd::loss::tanh_gaussian_forward<V>;
  t.tanh_gaussian_backward = simd::loss::tanh_gaussian_backward<V>;
  t.gaussian_nll_forward = simd::loss::gaussian_nll_forward<V>;
  t.gaussian_nll_backward = simd::loss::gaussian_nll_backward<V>;
  t.club_terms = simd::loss::club_terms<V>;
  t.focal_loss = simd::loss::focal_loss<V>;
}

}  // namespace csro::kernels::detail
