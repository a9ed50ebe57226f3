// Reference dense-layer and optimizer kernels: plain loops, one std::fma chain per output, in the
// order the SIMD variants reproduce lane by lane (kernels/README.md, "Dense kernels, Adam and the
// FMA policy").
#include <cmath>
#include <cstddef>

#include "kernels/detail/parts.hpp"

namespace csro::kernels::detail {
namespace {

void gemm_ref(const GemmArgs& g) {
  if (g.m <= 0 || g.n <= 0) return;
  for (int i = 0; i < g.m; ++i) {
    float* c = g.c + i * g.ldc;
    // the row of C holds the n running chains (storing a float is exact), so B is read along
    // its rows; each C[i,j] is still init then fma over p = 0..k-1 in order
    for (int j = 0; j < g.n; ++j) c[j] = g.bias ? g.bias[j] : (g.accumulate ? c[j] : 0.0f);
    for (int p = 0; p < g.k; ++p) {
      const float a = g.a[i * g.a_row_stride + p * g.a_col_stride];
      const float* b = g.b + p * g.ldb;
      for (int j = 0; j < g.n; ++j) c[j] = std::fma(a, b[j], c[j]);
    }
    if (g.act == Act::relu)
      for (int j = 0; j < g.n; ++j) c[j] = c[j] > 0.0f ? c[j] : 0.0f;
    // tanh goes through the shared polynomial so its bits match the SIMD variants
    if (g.act == Act::tanh) tanh_ref(static_cast<std::size_t>(g.n), c, c);
  }
}

// Each column is one chain from its initial value: out = ((init + x0) + x1) + ..., so summing
// rows in two calls (the second with accumulate) equals one call over all of them.
void colsum_ref(int rows, int n, const float* x, std::ptrdiff_t ldx, float* out, bool accumulate) {
  for (int j = 0; j < n; ++j) {
    float acc = accumulate ? out[j] : 0.0f;
    for (int r = 0; r < rows; ++r) acc = acc + x[r * ldx + j];
    out[j] = acc;
  }
}

void act_backward_ref(Act act, std::size_t count, const float* y, const float* dy, float* dz) {
  for (std::size_t i = 0; i < count; ++i) {
    switch (act) {
      case Act::identity:
        dz[i] = dy[i];
        break;
      case Act::relu:
        dz[i] = y[i] > 0.0f ? dy[i] : 0.0f;
        break;
      case Act::tanh:
        dz[i] = dy[i] * std::fma(-y[i], y[i], 1.0f);
        break;
    }
  }
}

void adam_ref(std::size_t count, float* param, const float* grad, float* m, float* v,
              const AdamArgs& args) {
  const float c1 = 1.0f - args.beta1, c2 = 1.0f - args.beta2;
  for (std::size_t i = 0; i < count; ++i) {
    const float g = grad[i];
    const float mi = args.beta1 * m[i] + c1 * g;
    const float vi = args.beta2 * v[i] + (c2 * g) * g;
    const float denom = std::sqrt(vi) / args.sqrt_bc2 + args.eps;
    param[i] = param[i] - args.step_size * (mi / denom);
    m[i] = mi;
    v[i] = vi;
  }
}

}  // namespace

constinit const DenseKernels dense_ref{
    .gemm = gemm_ref,
    .colsum = colsum_ref,
    .act_backward = act_backward_ref,
    .adam = adam_ref,
};

}  // namespace csro::kernels::detail
