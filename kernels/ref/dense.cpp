// Reference dense-layer and optimizer kernels: plain loops, one std::fma chain per output, in the
// order the SIMD variants reproduce lane by lane.
#include <cmath>

#include "kernels/detail/fill.hpp"

namespace csro::kernels::detail {
namespace {

float apply(Act act, float x) {
  switch (act) {
    case Act::identity: return x;
    case Act::relu: return x > 0.0f ? x : 0.0f;
    case Act::tanh: return 0.0f;  // TODO(kernels helper): shared polynomial tanh
  }
  return x;
}

void gemm_ref(const GemmArgs& g) {
  for (int i = 0; i < g.m; ++i) {
    for (int j = 0; j < g.n; ++j) {
      float acc = g.bias ? g.bias[j] : (g.accumulate ? g.c[i * g.ldc + j] : 0.0f);
      for (int p = 0; p < g.k; ++p)
        acc = std::fma(g.a[i * g.a_row_stride + p * g.a_col_stride], g.b[p * g.ldb + j], acc);
      g.c[i * g.ldc + j] = apply(g.act, acc);
    }
  }
}

}  // namespace

void fill_dense_ref(KernelTable& t) { t.gemm = gemm_ref; }

}  // namespace csro::kernels::detail
