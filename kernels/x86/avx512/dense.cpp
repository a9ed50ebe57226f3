// AVX-512 dense-layer and optimizer kernels. Every lane runs the reference's chain for its own
// output (vectorised across j, broadcast A[i,p], sequential in p), so results equal kernels/ref
// bit for bit; see kernels/README.md "Dense kernels, Adam and the FMA policy".
//
// Only intrinsics and plain arithmetic here: an out-of-line std:: template instantiated in this
// TU would carry AVX-512 code, and the linker may pick it for a caller in another TU.
#include <cstddef>
#include <immintrin.h>

#include "kernels/detail/fill.hpp"

namespace csro::kernels::detail {
namespace {

constexpr int kW = 16;  // floats per zmm
constexpr int kMr = 6;  // rows per micro-tile
constexpr int kNv = 4;  // zmm per micro-tile row: 6 x 4 = 24 accumulators of 32 registers
// cache blocks: a K x 64 panel of B (64 KiB) is reused by every tile of an M block, and the
// M x K block of A (192 KiB) by every panel; both stay in L2
constexpr int kKc = 256;
constexpr int kMc = 192;

__mmask16 tail_mask(int cols) noexcept {  // cols in 1..16
  return static_cast<__mmask16>((1u << cols) - 1u);
}

struct Tile {
  const float* a;
  std::ptrdiff_t rs, cs;
  const float* b;
  std::ptrdiff_t ldb;
  float* c;
  std::ptrdiff_t ldc;
  int k;
  const float* bias;  // init from bias (first K block only)
  bool load_c;        // init from C (accumulate, or a later K block)
  bool relu;          // last K block with Act::relu
  __mmask16 last;     // lanes of the last zmm column in use
};

// MR rows x NV zmm columns, accumulators live in registers for the whole K loop. TAIL masks the
// last column vector (loads and stores) so nothing past column n is touched.
template <int MR, int NV, bool TAIL>
void tile(const Tile& t) noexcept {
  const __mmask16 full = 0xFFFF;
  __m512 acc[MR][NV];
  if (t.load_c) {
#pragma GCC unroll 8
    for (int r = 0; r < MR; ++r)
#pragma GCC unroll 4
      for (int v = 0; v < NV; ++v)
        acc[r][v] =
            _mm512_maskz_loadu_ps(TAIL && v == NV - 1 ? t.last : full, t.c + r * t.ldc + v * kW);
  } else if (t.bias) {
#pragma GCC unroll 4
    for (int v = 0; v < NV; ++v) {
      const __m512 bv = _mm512_maskz_loadu_ps(TAIL && v == NV - 1 ? t.last : full, t.bias + v * kW);
#pragma GCC unroll 8
      for (int r = 0; r < MR; ++r) acc[r][v] = bv;
    }
  } else {
#pragma GCC unroll 8
    for (int r = 0; r < MR; ++r)
#pragma GCC unroll 4
      for (int v = 0; v < NV; ++v) acc[r][v] = _mm512_setzero_ps();
  }

  const float* a = t.a;
  const float* b = t.b;
  // locals, so the stores below need not reload fields that a float store might alias
  const std::ptrdiff_t rs = t.rs, cs = t.cs, ldb = t.ldb, ldc = t.ldc;
  const int k = t.k;
  float* const c = t.c;
  for (int p = 0; p < k; ++p) {
    __m512 bv[NV];
#pragma GCC unroll 4
    for (int v = 0; v < NV; ++v)
      bv[v] = TAIL && v == NV - 1 ? _mm512_maskz_loadu_ps(t.last, b + v * kW)
                                  : _mm512_loadu_ps(b + v * kW);
#pragma GCC unroll 8
    for (int r = 0; r < MR; ++r) {
      const __m512 av = _mm512_set1_ps(a[r * rs]);
#pragma GCC unroll 4
      for (int v = 0; v < NV; ++v) acc[r][v] = _mm512_fmadd_ps(av, bv[v], acc[r][v]);
    }
    a += cs;
    b += ldb;
  }

  if (t.relu) {
    // max(x, 0) returns its second operand for NaN and for -0, i.e. exactly x > 0 ? x : 0.
    // (the maskz forms dodge GCC 12's -Wmaybe-uninitialized in _mm512_undefined_ps, PR105593)
    const __m512 zero = _mm512_setzero_ps();
#pragma GCC unroll 8
    for (int r = 0; r < MR; ++r)
#pragma GCC unroll 4
      for (int v = 0; v < NV; ++v) acc[r][v] = _mm512_maskz_max_ps(full, acc[r][v], zero);
  }
#pragma GCC unroll 8
  for (int r = 0; r < MR; ++r)
#pragma GCC unroll 4
    for (int v = 0; v < NV; ++v) {
      float* dst = c + r * ldc + v * kW;
      if (TAIL && v == NV - 1)
        _mm512_mask_storeu_ps(dst, t.last, acc[r][v]);
      else
        _mm512_storeu_ps(dst, acc[r][v]);
    }
}

using TileFn = void (*)(const Tile&) noexcept;

template <int MR>
constexpr TileFn pick_nv(int nv, bool tail) {
  switch (nv) {
    case 1:
      return tail ? tile<MR, 1, true> : tile<MR, 1, false>;
    case 2:
      return tail ? tile<MR, 2, true> : tile<MR, 2, false>;
    case 3:
      return tail ? tile<MR, 3, true> : tile<MR, 3, false>;
    default:
      return tail ? tile<MR, 4, true> : tile<MR, 4, false>;
  }
}

TileFn pick(int mr, int nv, bool tail) {
  switch (mr) {
    case 1:
      return pick_nv<1>(nv, tail);
    case 2:
      return pick_nv<2>(nv, tail);
    case 3:
      return pick_nv<3>(nv, tail);
    case 4:
      return pick_nv<4>(nv, tail);
    case 5:
      return pick_nv<5>(nv, tail);
    default:
      return pick_nv<6>(nv, tail);
  }
}

void gemm_avx512(const GemmArgs& g) {
  if (g.m <= 0 || g.n <= 0) return;
  // K blocks: the accumulator goes through C between blocks, which is exact (a float stored and
  // reloaded), so each output is still one sequential chain over p. M and N blocks only choose
  // which outputs are computed when.
  int k0 = 0;
  do {
    const int kc = g.k - k0 < kKc ? g.k - k0 : kKc;
    const bool first = k0 == 0, last = k0 + kc >= g.k;
    Tile t{};
    t.rs = g.a_row_stride;
    t.cs = g.a_col_stride;
    t.ldb = g.ldb;
    t.ldc = g.ldc;
    t.k = kc;
    const float* bias = first ? g.bias : nullptr;
    t.load_c = !first || g.accumulate;
    t.relu = last && g.act == Act::relu;
    for (int ic = 0; ic < g.m; ic += kMc) {
      const int i_end = g.m - ic < kMc ? g.m : ic + kMc;
      for (int j0 = 0; j0 < g.n; j0 += kNv * kW) {
        const int cols = g.n - j0 < kNv * kW ? g.n - j0 : kNv * kW;
        const int nv = (cols + kW - 1) / kW;
        const bool tail = cols % kW != 0;
        t.last = tail ? tail_mask(cols % kW) : static_cast<__mmask16>(0xFFFF);
        t.bias = bias ? bias + j0 : nullptr;
        const TileFn full = pick(kMr, nv, tail);
        for (int i0 = ic; i0 < i_end; i0 += kMr) {
          const int rows = i_end - i0 < kMr ? i_end - i0 : kMr;
          t.a = g.a + i0 * g.a_row_stride + static_cast<std::ptrdiff_t>(k0) * g.a_col_stride;
          t.b = g.b + static_cast<std::ptrdiff_t>(k0) * g.ldb + j0;
          t.c = g.c + i0 * g.ldc + j0;
          (rows == kMr ? full : pick(rows, nv, tail))(t);
        }
      }
    }
    k0 += kc;
  } while (k0 < g.k);
  if (g.act == Act::tanh)
    for (int i = 0; i < g.m; ++i) {
      float* row = g.c + i * g.ldc;
      tanh_avx512(static_cast<std::size_t>(g.n), row, row);
    }
}

// Column sums, 8 zmm (128 columns) per pass over the rows; each lane adds its rows in order.
template <int NV, bool TAIL>
void colsum_block(int rows, const float* x, std::ptrdiff_t ldx, float* out, bool accumulate,
                  __mmask16 last) noexcept {
  const __mmask16 full = 0xFFFF;
  __m512 acc[NV];
#pragma GCC unroll 8
  for (int v = 0; v < NV; ++v)
    acc[v] = accumulate ? _mm512_maskz_loadu_ps(TAIL && v == NV - 1 ? last : full, out + v * kW)
                        : _mm512_setzero_ps();
  for (int r = 0; r < rows; ++r) {
    const float* xr = x + r * ldx;
#pragma GCC unroll 8
    for (int v = 0; v < NV; ++v)
      acc[v] = _mm512_add_ps(acc[v], TAIL && v == NV - 1 ? _mm512_maskz_loadu_ps(last, xr + v * kW)
                                                         : _mm512_loadu_ps(xr + v * kW));
  }
#pragma GCC unroll 8
  for (int v = 0; v < NV; ++v) {
    if (TAIL && v == NV - 1)
      _mm512_mask_storeu_ps(out + v * kW, last, acc[v]);
    else
      _mm512_storeu_ps(out + v * kW, acc[v]);
  }
}

template <int NV>
void colsum_nv(int rows, const float* x, std::ptrdiff_t ldx, float* out, bool accumulate,
               int cols) noexcept {
  if (cols % kW == 0)
    colsum_block<NV, false>(rows, x, ldx, out, accumulate, 0xFFFF);
  else
    colsum_block<NV, true>(rows, x, ldx, out, accumulate, tail_mask(cols % kW));
}

void colsum_avx512(int rows, int n, const float* x, std::ptrdiff_t ldx, float* out,
                   bool accumulate) {
  constexpr int kBlock = 8 * kW;
  for (int j0 = 0; j0 < n; j0 += kBlock) {
    const int cols = n - j0 < kBlock ? n - j0 : kBlock;
    const float* xj = x + j0;
    float* oj = out + j0;
    switch ((cols + kW - 1) / kW) {
      case 1:
        colsum_nv<1>(rows, xj, ldx, oj, accumulate, cols);
        break;
      case 2:
        colsum_nv<2>(rows, xj, ldx, oj, accumulate, cols);
        break;
      case 3:
        colsum_nv<3>(rows, xj, ldx, oj, accumulate, cols);
        break;
      case 4:
        colsum_nv<4>(rows, xj, ldx, oj, accumulate, cols);
        break;
      case 5:
        colsum_nv<5>(rows, xj, ldx, oj, accumulate, cols);
        break;
      case 6:
        colsum_nv<6>(rows, xj, ldx, oj, accumulate, cols);
        break;
      case 7:
        colsum_nv<7>(rows, xj, ldx, oj, accumulate, cols);
        break;
      default:
        colsum_nv<8>(rows, xj, ldx, oj, accumulate, cols);
        break;
    }
  }
}

__mmask16 mask_for(std::size_t left) noexcept {
  return left >= static_cast<std::size_t>(kW) ? static_cast<__mmask16>(0xFFFF)
                                              : tail_mask(static_cast<int>(left));
}

void act_backward_avx512(Act act, std::size_t count, const float* y, const float* dy, float* dz) {
  const __m512 zero = _mm512_setzero_ps(), one = _mm512_set1_ps(1.0f);
  for (std::size_t i = 0; i < count; i += kW) {
    const __mmask16 k = mask_for(count - i);
    const __m512 d = _mm512_maskz_loadu_ps(k, dy + i);
    __m512 r = d;
    if (act == Act::relu) {
      // y > 0 ? dy : 0 (ordered compare: NaN y gives 0, as in the reference)
      const __mmask16 pos =
          _mm512_mask_cmp_ps_mask(k, _mm512_maskz_loadu_ps(k, y + i), zero, _CMP_GT_OQ);
      r = _mm512_maskz_mov_ps(pos, d);
    } else if (act == Act::tanh) {
      const __m512 yy = _mm512_maskz_loadu_ps(k, y + i);
      r = _mm512_mul_ps(d, _mm512_fnmadd_ps(yy, yy, one));  // fnmadd(y, y, 1) = fma(-y, y, 1)
    }
    _mm512_mask_storeu_ps(dz + i, k, r);
  }
}

void adam_avx512(std::size_t count, float* param, const float* grad, float* m, float* v,
                 const AdamArgs& args) {
  const __m512 b1 = _mm512_set1_ps(args.beta1), c1 = _mm512_set1_ps(1.0f - args.beta1);
  const __m512 b2 = _mm512_set1_ps(args.beta2), c2 = _mm512_set1_ps(1.0f - args.beta2);
  const __m512 eps = _mm512_set1_ps(args.eps), step = _mm512_set1_ps(args.step_size);
  const __m512 bc2 = _mm512_set1_ps(args.sqrt_bc2);
  for (std::size_t i = 0; i < count; i += kW) {
    const __mmask16 k = mask_for(count - i);
    const __m512 g = _mm512_maskz_loadu_ps(k, grad + i);
    const __m512 mi =
        _mm512_add_ps(_mm512_mul_ps(b1, _mm512_maskz_loadu_ps(k, m + i)), _mm512_mul_ps(c1, g));
    const __m512 vi = _mm512_add_ps(_mm512_mul_ps(b2, _mm512_maskz_loadu_ps(k, v + i)),
                                    _mm512_mul_ps(_mm512_mul_ps(c2, g), g));
    const __m512 denom = _mm512_add_ps(_mm512_div_ps(_mm512_maskz_sqrt_ps(k, vi), bc2), eps);
    const __m512 p = _mm512_sub_ps(_mm512_maskz_loadu_ps(k, param + i),
                                   _mm512_mul_ps(step, _mm512_div_ps(mi, denom)));
    _mm512_mask_storeu_ps(m + i, k, mi);
    _mm512_mask_storeu_ps(v + i, k, vi);
    _mm512_mask_storeu_ps(param + i, k, p);
  }
}

}  // namespace

void fill_dense_avx512(KernelTable& t) {
  t.gemm = gemm_avx512;
  t.colsum = colsum_avx512;
  t.act_backward = act_backward_avx512;
  t.adam = adam_avx512;
}

}  // namespace csro::kernels::detail
