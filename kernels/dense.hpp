// The dense-layer and optimizer kernels of the SIMD variants (gemm, colsum, act_backward, Adam),
// written once against the SIMD vocabulary (simd.hpp) as math.hpp is. kernels/x86/*/dense.cpp
// instantiate them with their ISA's vector type and register-blocking shape (a `GemmShape`).
//
// Every lane runs the reference's chain for its own output (vectorised across j, broadcast
// A[i,p], sequential in p; for N = 1 across i instead, one row of C per lane), so the results
// equal kernels/ref bit for bit whatever the shape; see kernels/README.md "Dense kernels, Adam and
// the FMA policy". Only builtins and vocabulary ops here: no inline std:: helpers (the ODR note
// in simd.hpp).
//
// A variant's register blocking is a GemmShape (below), its constants chosen by measurement in
// its dense.cpp; the blocking decides only which outputs are computed when, never a bit of them.
#pragma once

#include <cstddef>

#include "kernels/kernels.hpp"
#include "kernels/simd.hpp"

namespace csro::kernels::simd {
inline namespace CSRO_SIMD_ABI {
namespace dense {

// The blocking of one ISA: V its vector type, kRegs its vector registers, the main micro-tile of
// MR rows x NV vectors (MR * NV accumulators), kCv chains per pass of the N = 1 X^T path, and
// the variant's elementwise tanh (the gemm's tanh epilogue, so gemm + tanh = gemm, then tanh).
template <class Vec, int Regs, int MR, int NV, int ColChains,
          void (*Tanh)(std::size_t, const float*, float*) noexcept>
struct GemmShape {
  using V = Vec;
  static constexpr int kRegs = Regs, kMr = MR, kNv = NV, kCv = ColChains;
  // the last M % kMr rows (all of M when M < kMr) run wide tiles across N: the most vectors (a
  // power of two, at most half the registers) whose accumulators fit in the main tile's count,
  // so that a 1-row product still keeps enough independent chains to cover the FMA latency
  static constexpr int wide_nv(int mr) {
    int nv = kRegs / 2;
    while (nv > 1 && mr * nv > kMr * kNv) nv /= 2;
    return nv;
  }
  // cache blocks: K blocks of 256; M blocks of about 192 rows (whole tiles), whose A block
  // (192 KiB) stays in L2 for every panel of B; the X^T form packs each tile of A once per 256
  // columns of C
  static constexpr int kKc = 256, kMc = 192 / MR * MR, kNc = 256;
  static constexpr int kRv =
      4;  // N = 1, forward: 4 vectors of rows, chains while the next transposes
  static void tanh(std::size_t n, const float* x, float* y) noexcept { Tanh(n, x, y); }
};

// ---- the micro-tile -----------------------------------------------------------------------------
template <class V>
struct Tile {
  const float* a;
  std::ptrdiff_t rs, cs;
  const float* b;
  std::ptrdiff_t ldb;
  float* c;
  std::ptrdiff_t ldc;
  int k;
  const float* bias;   // init from bias (first K block only)
  bool load_c;         // init from C (accumulate, or a later K block)
  bool relu;           // last K block with Act::relu
  typename V::M last;  // lanes of the last vector column in use
};

// MR rows x NV vector columns, accumulators live in registers for the whole K loop. TAIL masks the
// last column vector (loads and stores) so nothing past column n is touched.
template <class S, int MR, int NV, bool TAIL>
void tile(const Tile<typename S::V>& t) noexcept {
  using V = typename S::V;
  constexpr int W = V::W;
  const typename V::M last = t.last;
  // `v` is a constant once the loops unroll, so each call is one plain or masked instruction
  auto load = [last](const float* p, int v) noexcept {
    return TAIL && v == NV - 1 ? V::loadu_masked(p, last) : V::loadu(p);
  };
  V acc[MR][NV];
  if (t.load_c) {
#pragma GCC unroll 8
    for (int r = 0; r < MR; ++r)
#pragma GCC unroll 16
      for (int v = 0; v < NV; ++v) acc[r][v] = load(t.c + r * t.ldc + v * W, v);
  } else if (t.bias) {
#pragma GCC unroll 16
    for (int v = 0; v < NV; ++v) {
      const V bv = load(t.bias + v * W, v);
#pragma GCC unroll 8
      for (int r = 0; r < MR; ++r) acc[r][v] = bv;
    }
  } else {
#pragma GCC unroll 8
    for (int r = 0; r < MR; ++r)
#pragma GCC unroll 16
      for (int v = 0; v < NV; ++v) acc[r][v] = V::zero();
  }

  const float* a = t.a;
  const float* b = t.b;
  // locals, so the stores below need not reload fields that a float store might alias
  const std::ptrdiff_t rs = t.rs, cs = t.cs, ldb = t.ldb, ldc = t.ldc;
  const int k = t.k;
  float* const c = t.c;
  for (int p = 0; p < k; ++p) {
    if constexpr (MR * NV + NV + 1 <= S::kRegs) {
      V bv[NV];
#pragma GCC unroll 16
      for (int v = 0; v < NV; ++v) bv[v] = load(b + v * W, v);
#pragma GCC unroll 8
      for (int r = 0; r < MR; ++r) {
        const V av = V::set1(a[r * rs]);
#pragma GCC unroll 16
        for (int v = 0; v < NV; ++v) acc[r][v] = fma(av, bv[v], acc[r][v]);
      }
    } else {
      // too many B vectors to hold at once: keep the MR broadcasts instead
      V av[MR];
#pragma GCC unroll 8
      for (int r = 0; r < MR; ++r) av[r] = V::set1(a[r * rs]);
#pragma GCC unroll 16
      for (int v = 0; v < NV; ++v) {
        const V bv = load(b + v * W, v);
#pragma GCC unroll 8
        for (int r = 0; r < MR; ++r) acc[r][v] = fma(av[r], bv, acc[r][v]);
      }
    }
    a += cs;
    b += ldb;
  }

  if (t.relu) {
    // max(x, 0) returns its second operand for NaN and for -0, i.e. exactly x > 0 ? x : 0
    const V zero = V::zero();
#pragma GCC unroll 8
    for (int r = 0; r < MR; ++r)
#pragma GCC unroll 16
      for (int v = 0; v < NV; ++v) acc[r][v] = max(acc[r][v], zero);
  }
#pragma GCC unroll 8
  for (int r = 0; r < MR; ++r)
#pragma GCC unroll 16
    for (int v = 0; v < NV; ++v) {
      float* dst = c + r * ldc + v * W;
      if (TAIL && v == NV - 1)
        acc[r][v].storeu_masked(dst, last);
      else
        acc[r][v].storeu(dst);
    }
}

template <class S>
using TileFn = void (*)(const Tile<typename S::V>&) noexcept;

// tile<MR, nv, tail> for nv in 1..NV
template <class S, int MR, int NV>
TileFn<S> pick_nv(int nv, bool tail) noexcept {
  if constexpr (NV > 1)
    if (nv < NV) return pick_nv<S, MR, NV - 1>(nv, tail);
  return tail ? tile<S, MR, NV, true> : tile<S, MR, NV, false>;
}

// the main tile for mr = kMr, the wide tiles of S::wide_nv(mr) vectors below it
template <class S, int MR = 1>
TileFn<S> pick(int mr, int nv, bool tail) noexcept {
  if constexpr (MR < S::kMr) {
    if (mr == MR) return pick_nv<S, MR, S::wide_nv(MR)>(nv, tail);
    return pick<S, MR + 1>(mr, nv, tail);
  } else {
    return pick_nv<S, S::kMr, S::kNv>(nv, tail);
  }
}

// Copies A[i0 + r, p] (r < kMr, p < kc) of the X^T form (a_row_stride 1) to buf[p * kMr + r]:
// the tile then reads kMr contiguous floats per p instead of one line per p at stride ld_x,
// which alias in L1. Copying is exact. buf needs kc * kMr + W floats (each store writes W).
template <class S>
void pack_rows_t(const float* a, std::ptrdiff_t cs, int kc, float* buf) noexcept {
  using V = typename S::V;
  static_assert(S::kMr <= V::W, "one masked load per packed row of A");
  const typename V::M rows = V::first(S::kMr);
  for (int p = 0; p < kc; ++p) V::loadu_masked(a + p * cs, rows).storeu(buf + p * S::kMr);
}

// ---- N = 1 --------------------------------------------------------------------------------------
// C[i,0] with a row stride: contiguous when ldc == 1, else through a small buffer
template <class V>
inline V load_col(const float* c, std::ptrdiff_t ldc, int n, typename V::M m) noexcept {
  if (ldc == 1) return V::loadu_masked(c, m);
  alignas(64) float tmp[V::W] = {};
  for (int l = 0; l < n; ++l) tmp[l] = c[l * ldc];
  return V::load(tmp);
}

template <class V>
inline void store_col(float* c, std::ptrdiff_t ldc, int n, typename V::M m, V x) noexcept {
  if (ldc == 1) {
    x.storeu_masked(c, m);
    return;
  }
  alignas(64) float tmp[V::W];
  x.store(tmp);
  for (int l = 0; l < n; ++l) c[l * ldc] = tmp[l];
}

// X^T form (a_row_stride 1, the weight gradient of a 1-output layer): W consecutive outputs
// C[i,0] per vector, B[p,0] broadcast. Still one chain per output, in p order. The last vector is
// masked by `last` (possibly full). rows = W * (NV - 1) + lanes of last.
template <class V>
struct ColTile {
  const float* a;
  std::ptrdiff_t cs;
  const float* b;
  std::ptrdiff_t ldb;
  float* c;
  std::ptrdiff_t ldc;
  int k, rows;
  float init;  // bias[0], or 0
  bool load_c, relu;
  typename V::M last;
};

template <class V, int NV>
void col_tile(const ColTile<V>& t) noexcept {
  constexpr int W = V::W;
  const typename V::M last = t.last;
  // lanes past `rows` hold garbage that is never stored
  V acc[NV];
#pragma GCC unroll 16
  for (int v = 0; v < NV; ++v) {
    const int n = v == NV - 1 ? t.rows - v * W : W;
    acc[v] = t.load_c ? load_col<V>(t.c + v * W * t.ldc, t.ldc, n, V::first(n)) : V::set1(t.init);
  }
  const float* a = t.a;
  const float* b = t.b;
  const std::ptrdiff_t cs = t.cs, ldb = t.ldb;
  const int k = t.k;
  for (int p = 0; p < k; ++p) {
    const V bv = V::set1(*b);
#pragma GCC unroll 16
    for (int v = 0; v < NV; ++v) {
      const V av = v == NV - 1 ? V::loadu_masked(a + v * W, last) : V::loadu(a + v * W);
      acc[v] = fma(av, bv, acc[v]);
    }
    a += cs;
    b += ldb;
  }
#pragma GCC unroll 16
  for (int v = 0; v < NV; ++v) {
    if (t.relu) acc[v] = max(acc[v], V::zero());
    const int n = v == NV - 1 ? t.rows - v * W : W;
    store_col(t.c + v * W * t.ldc, t.ldc, n, V::first(n), acc[v]);
  }
}

template <class V>
using ColTileFn = void (*)(const ColTile<V>&) noexcept;

template <class V, int NV>
ColTileFn<V> pick_col(int nv) noexcept {
  if constexpr (NV > 1)
    if (nv < NV) return pick_col<V, NV - 1>(nv);
  return col_tile<V, NV>;
}

template <class S>
void gemm_n1_t(const GemmArgs& g) noexcept {
  using V = typename S::V;
  constexpr int W = V::W, kSpan = S::kCv * W;  // outputs per pass, kCv chains
  ColTile<V> t{};
  t.cs = g.a_col_stride;
  t.b = g.b;
  t.ldb = g.ldb;
  t.ldc = g.ldc;
  t.k = g.k;
  t.init = g.bias ? g.bias[0] : 0.0f;
  t.load_c = g.accumulate;
  t.relu = g.act == Act::relu;
  for (int i0 = 0; i0 < g.m; i0 += kSpan) {
    const int rows = g.m - i0 < kSpan ? g.m - i0 : kSpan;
    const int nv = (rows + W - 1) / W;
    t.rows = rows;
    t.last = V::first(rows - (nv - 1) * W);
    t.a = g.a + i0;
    t.c = g.c + i0 * g.ldc;
    pick_col<V, S::kCv>(nv)(t);
  }
}

// Forward form (a_col_stride 1): each output is a dot product over a row of A. RV vectors of W
// rows each hold one chain per row; every block of W p is loaded row-wise and transposed in
// registers, so lane l of the vector for p is A[i0 + l, p], and the chain runs in p order.
template <class V, int RV>
void row_tile(const float* a, std::ptrdiff_t rs, const float* b, std::ptrdiff_t ldb, float* c,
              std::ptrdiff_t ldc, int k, int rows, float init, bool load_c, bool relu) noexcept {
  constexpr int W = V::W;
  V acc[RV];
#pragma GCC unroll 4
  for (int v = 0; v < RV; ++v) {
    const int n = rows - v * W < W ? rows - v * W : W;
    acc[v] = load_c ? load_col<V>(c + v * W * ldc, ldc, n, V::first(n)) : V::set1(init);
  }
  for (int p0 = 0; p0 < k; p0 += W) {
    const int kt = k - p0 < W ? k - p0 : W;
    const typename V::M km = V::first(kt);
#pragma GCC unroll 4
    for (int v = 0; v < RV; ++v) {
      V r[W];
      const int n = rows - v * W < W ? rows - v * W : W;
#pragma GCC unroll 16
      for (int l = 0; l < W; ++l)
        r[l] = l < n ? V::loadu_masked(a + (v * W + l) * rs + p0, km) : V::zero();
      transpose(r);
      if (kt == W) {
#pragma GCC unroll 16
        for (int q = 0; q < W; ++q) acc[v] = fma(r[q], V::set1(b[(p0 + q) * ldb]), acc[v]);
      } else {
        alignas(64) float buf[W * W];
#pragma GCC unroll 16
        for (int q = 0; q < W; ++q) r[q].store(buf + q * W);
        for (int q = 0; q < kt; ++q)
          acc[v] = fma(V::load(buf + q * W), V::set1(b[(p0 + q) * ldb]), acc[v]);
      }
    }
  }
#pragma GCC unroll 4
  for (int v = 0; v < RV; ++v) {
    if (relu) acc[v] = max(acc[v], V::zero());
    const int n = rows - v * W < W ? rows - v * W : W;
    store_col(c + v * W * ldc, ldc, n, V::first(n), acc[v]);
  }
}

template <class V, int RV>
void row_tiles(const GemmArgs& g, int i0, int rows, float init, bool relu) noexcept {
  if constexpr (RV > 1)
    if ((rows + V::W - 1) / V::W < RV) return row_tiles<V, RV - 1>(g, i0, rows, init, relu);
  row_tile<V, RV>(g.a + i0 * g.a_row_stride, g.a_row_stride, g.b, g.ldb, g.c + i0 * g.ldc, g.ldc,
                  g.k, rows, init, g.accumulate, relu);
}

template <class S>
void gemm_n1_rows(const GemmArgs& g) noexcept {
  constexpr int kSpan = S::kRv * S::V::W;
  const float init = g.bias ? g.bias[0] : 0.0f;
  const bool relu = g.act == Act::relu;
  for (int i0 = 0; i0 < g.m; i0 += kSpan)
    row_tiles<typename S::V, S::kRv>(g, i0, g.m - i0 < kSpan ? g.m - i0 : kSpan, init, relu);
}

// ---- gemm ---------------------------------------------------------------------------------------
// K blocks: the accumulator goes through C between blocks, which is exact (a float stored and
// reloaded), so each output is still one sequential chain over p. M and N blocks only choose which
// outputs are computed when.
template <class S>
void gemm_blocked(const GemmArgs& g, bool xt) noexcept {
  using V = typename S::V;
  constexpr int W = V::W, kMr = S::kMr, kTileCols = S::kNv * W;
  static_assert(S::kMc % kMr == 0, "M blocks of whole tiles");
  const int m_main = g.m - g.m % kMr;  // kMr-row tiles; the rest run wide tiles across N
  alignas(64) float packed[kMr * S::kKc + W];
  int k0 = 0;
  do {
    const int kc = g.k - k0 < S::kKc ? g.k - k0 : S::kKc;
    const bool first = k0 == 0, last = k0 + kc >= g.k;
    Tile<V> t{};
    t.rs = g.a_row_stride;
    t.cs = g.a_col_stride;
    t.ldb = g.ldb;
    t.ldc = g.ldc;
    t.k = kc;
    const float* bias = first ? g.bias : nullptr;
    t.load_c = !first || g.accumulate;
    t.relu = last && g.act == Act::relu;
    const float* a_k = g.a + static_cast<std::ptrdiff_t>(k0) * g.a_col_stride;
    const float* b_k = g.b + static_cast<std::ptrdiff_t>(k0) * g.ldb;
    auto set_cols = [&](int j0, int cols) {
      t.last = V::first(cols - (cols - 1) / W * W);
      t.bias = bias ? bias + j0 : nullptr;
      t.b = b_k + j0;
    };
    if (xt) {
      // pack each tile's A once per kNc columns of C; the tile then walks the panels
      for (int jc = 0; jc < g.n; jc += S::kNc) {
        const int jc_end = g.n - jc < S::kNc ? g.n : jc + S::kNc;
        for (int i0 = 0; i0 < m_main; i0 += kMr) {
          pack_rows_t<S>(a_k + i0, g.a_col_stride, kc, packed);
          for (int j0 = jc; j0 < jc_end; j0 += kTileCols) {
            const int cols = jc_end - j0 < kTileCols ? jc_end - j0 : kTileCols;
            set_cols(j0, cols);
            Tile<V> tp = t;
            tp.a = packed;
            tp.rs = 1;
            tp.cs = kMr;
            tp.c = g.c + i0 * g.ldc + j0;
            pick<S>(kMr, (cols + W - 1) / W, cols % W != 0)(tp);
          }
        }
      }
    } else {
      for (int ic = 0; ic < m_main; ic += S::kMc) {
        const int i_end = m_main - ic < S::kMc ? m_main : ic + S::kMc;
        for (int j0 = 0; j0 < g.n; j0 += kTileCols) {
          const int cols = g.n - j0 < kTileCols ? g.n - j0 : kTileCols;
          set_cols(j0, cols);
          const TileFn<S> fn = pick<S>(kMr, (cols + W - 1) / W, cols % W != 0);
          for (int i0 = ic; i0 < i_end; i0 += kMr) {
            t.a = a_k + i0 * g.a_row_stride;
            t.c = g.c + i0 * g.ldc + j0;
            fn(t);
          }
        }
      }
    }
    if (m_main < g.m) {
      const int rows = g.m - m_main;
      const int step = S::wide_nv(rows) * W;
      t.a = a_k + m_main * g.a_row_stride;
      for (int j0 = 0; j0 < g.n; j0 += step) {
        const int cols = g.n - j0 < step ? g.n - j0 : step;
        set_cols(j0, cols);
        t.c = g.c + m_main * g.ldc + j0;
        pick<S>(rows, (cols + W - 1) / W, cols % W != 0)(t);
      }
    }
    k0 += kc;
  } while (k0 < g.k);
}

template <class S>
void gemm(const GemmArgs& g) noexcept {
  if (g.m <= 0 || g.n <= 0) return;
  const bool xt = g.a_row_stride == 1 && g.a_col_stride != 1;  // A = X^T by strides
  if (g.n == 1 && g.k > 0 && (xt || g.a_col_stride == 1)) {
    // N = 1: one lane per output row instead of one lane of a whole vector
    if (xt)
      gemm_n1_t<S>(g);
    else
      gemm_n1_rows<S>(g);
  } else {
    gemm_blocked<S>(g, xt);
  }
  if (g.act == Act::tanh)
    for (int i = 0; i < g.m; ++i) {
      float* row = g.c + i * g.ldc;
      S::tanh(static_cast<std::size_t>(g.n), row, row);
    }
}

// ---- colsum, act_backward, Adam -----------------------------------------------------------------
// Column sums, NV vectors of columns per pass over the rows; each lane adds its rows in order.
template <class V, int NV, bool TAIL>
void colsum_block(int rows, const float* x, std::ptrdiff_t ldx, float* out, bool accumulate,
                  typename V::M last) noexcept {
  constexpr int W = V::W;
  auto load = [last](const float* p, int v) noexcept {
    return TAIL && v == NV - 1 ? V::loadu_masked(p, last) : V::loadu(p);
  };
  V acc[NV];
#pragma GCC unroll 8
  for (int v = 0; v < NV; ++v) acc[v] = accumulate ? load(out + v * W, v) : V::zero();
  for (int r = 0; r < rows; ++r) {
    const float* xr = x + r * ldx;
#pragma GCC unroll 8
    for (int v = 0; v < NV; ++v) acc[v] = acc[v] + load(xr + v * W, v);
  }
#pragma GCC unroll 8
  for (int v = 0; v < NV; ++v) {
    if (TAIL && v == NV - 1)
      acc[v].storeu_masked(out + v * W, last);
    else
      acc[v].storeu(out + v * W);
  }
}

// colsum_block for the (cols + W - 1) / W vectors of one pass, at most NV
template <class V, int NV>
void colsum_pass(int rows, const float* x, std::ptrdiff_t ldx, float* out, bool accumulate,
                 int cols) noexcept {
  constexpr int W = V::W;
  if constexpr (NV > 1)
    if (cols <= (NV - 1) * W) return colsum_pass<V, NV - 1>(rows, x, ldx, out, accumulate, cols);
  if (cols % W == 0)
    colsum_block<V, NV, false>(rows, x, ldx, out, accumulate, V::first(W));
  else
    colsum_block<V, NV, true>(rows, x, ldx, out, accumulate, V::first(cols % W));
}

template <class V>
void colsum(int rows, int n, const float* x, std::ptrdiff_t ldx, float* out,
            bool accumulate) noexcept {
  constexpr int kVecs = 8, kBlock = kVecs * V::W;
  for (int j0 = 0; j0 < n; j0 += kBlock)
    colsum_pass<V, kVecs>(rows, x + j0, ldx, out + j0, accumulate,
                          n - j0 < kBlock ? n - j0 : kBlock);
}

// One vector of an elementwise kernel: full, or the masked tail (its loads and stores touch only
// the lanes below count). `full` is a constant where for_lanes inlines the body.
template <class V>
struct Lanes {
  typename V::M m;
  bool full;
  V load(const float* p) const noexcept { return full ? V::loadu(p) : V::loadu_masked(p, m); }
  void store(float* p, V x) const noexcept {
    if (full)
      x.storeu(p);
    else
      x.storeu_masked(p, m);
  }
};

// f(i, lanes) for i = 0, W, 2W, ... < count; only the last vector is masked
template <class V, class F>
inline void for_lanes(std::size_t count, F f) noexcept {
  constexpr std::size_t W = V::W;
  std::size_t i = 0;
  for (; i + W <= count; i += W) f(i, Lanes<V>{V::first(V::W), true});
  if (i < count) f(i, Lanes<V>{V::first(static_cast<int>(count - i)), false});
}

template <class V>
void act_backward(Act act, std::size_t count, const float* y, const float* dy, float* dz) noexcept {
  const V zero = V::zero(), one = V::set1(1.0f);
  for_lanes<V>(count, [&](std::size_t i, Lanes<V> l) noexcept {
    const V d = l.load(dy + i);
    V r = d;
    if (act == Act::relu)
      r = select(gt(l.load(y + i), zero), d, zero);  // ordered: NaN y gives 0, as in ref
    else if (act == Act::tanh)
      r = d * fnma(l.load(y + i), l.load(y + i), one);  // fnma(y, y, 1) = fma(-y, y, 1)
    l.store(dz + i, r);
  });
}

template <class V>
void adam(std::size_t count, float* param, const float* grad, float* m, float* v,
          const AdamArgs& args) noexcept {
  const V b1 = V::set1(args.beta1), c1 = V::set1(1.0f - args.beta1);
  const V b2 = V::set1(args.beta2), c2 = V::set1(1.0f - args.beta2);
  const V eps = V::set1(args.eps), step = V::set1(args.step_size);
  const V bc2 = V::set1(args.sqrt_bc2);
  for_lanes<V>(count, [&](std::size_t i, Lanes<V> l) noexcept {
    const V g = l.load(grad + i);
    const V mi = b1 * l.load(m + i) + c1 * g;
    const V vi = b2 * l.load(v + i) + (c2 * g) * g;
    const V denom = sqrt(vi) / bc2 + eps;
    const V p = l.load(param + i) - step * (mi / denom);
    l.store(m + i, mi);
    l.store(v + i, vi);
    l.store(param + i, p);
  });
}

// The variant's part of the table, laid out at compile time (constinit in each dense.cpp)
template <class S>
constexpr DenseKernels table() noexcept {
  using V = typename S::V;
  return {.gemm = gemm<S>, .colsum = colsum<V>, .act_backward = act_backward<V>, .adam = adam<V>};
}

}  // namespace dense
}  // namespace CSRO_SIMD_ABI
}  // namespace csro::kernels::simd
