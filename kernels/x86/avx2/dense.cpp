// AVX2+FMA dense-layer and optimizer kernels. Every lane runs the reference's chain for its own
// output (vectorised across j, broadcast A[i,p], sequential in p), so results equal kernels/ref
// bit for bit; see kernels/README.md "Dense kernels, Adam and the FMA policy".
//
// Only intrinsics and plain arithmetic here: an out-of-line std:: template instantiated in this
// TU would carry AVX2 code, and the linker may pick it for a caller in another TU.
#include <cstddef>
#include <immintrin.h>

#include "kernels/detail/fill.hpp"

namespace csro::kernels::detail {
namespace {

constexpr int kW = 8;   // floats per ymm
constexpr int kMr = 6;  // rows per micro-tile
constexpr int kNv = 2;  // ymm per micro-tile row: 6 x 2 = 12 accumulators + 2 B + 1 broadcast
// cache blocks: a K x 16 panel of B (16 KiB) stays in L1 for every tile of an M block, and the
// M x K block of A (192 KiB) in L2 for every panel
constexpr int kKc = 256;
constexpr int kMc = 192;

// lanes < cols set (cols may exceed 8: then every lane)
__m256i tail_mask(int cols) noexcept {
  return _mm256_cmpgt_epi32(_mm256_set1_epi32(cols), _mm256_setr_epi32(0, 1, 2, 3, 4, 5, 6, 7));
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
  __m256i last;       // lanes of the last ymm column in use
};

// `masked` is a constant after the tile loops unroll, so each call becomes one instruction
inline __m256 load(const float* p, __m256i mask, bool masked) noexcept {
  return masked ? _mm256_maskload_ps(p, mask) : _mm256_loadu_ps(p);
}

inline void store(float* p, __m256i mask, bool masked, __m256 x) noexcept {
  if (masked)
    _mm256_maskstore_ps(p, mask, x);
  else
    _mm256_storeu_ps(p, x);
}

// MR rows x NV ymm columns, accumulators live in registers for the whole K loop. TAIL masks the
// last column vector (loads and stores) so nothing past column n is touched.
template <int MR, int NV, bool TAIL>
void tile(const Tile& t) noexcept {
  __m256 acc[MR][NV];
  if (t.load_c) {
#pragma GCC unroll 8
    for (int r = 0; r < MR; ++r)
#pragma GCC unroll 4
      for (int v = 0; v < NV; ++v)
        acc[r][v] = load(t.c + r * t.ldc + v * kW, t.last, TAIL && v == NV - 1);
  } else if (t.bias) {
#pragma GCC unroll 4
    for (int v = 0; v < NV; ++v) {
      const __m256 bv = load(t.bias + v * kW, t.last, TAIL && v == NV - 1);
#pragma GCC unroll 8
      for (int r = 0; r < MR; ++r) acc[r][v] = bv;
    }
  } else {
#pragma GCC unroll 8
    for (int r = 0; r < MR; ++r)
#pragma GCC unroll 4
      for (int v = 0; v < NV; ++v) acc[r][v] = _mm256_setzero_ps();
  }

  const float* a = t.a;
  const float* b = t.b;
  // locals, so the stores below need not reload fields that a float store might alias
  const std::ptrdiff_t rs = t.rs, cs = t.cs, ldb = t.ldb, ldc = t.ldc;
  const int k = t.k;
  float* const c = t.c;
  for (int p = 0; p < k; ++p) {
    __m256 bv[NV];
#pragma GCC unroll 4
    for (int v = 0; v < NV; ++v) bv[v] = load(b + v * kW, t.last, TAIL && v == NV - 1);
#pragma GCC unroll 8
    for (int r = 0; r < MR; ++r) {
      const __m256 av = _mm256_broadcast_ss(a + r * rs);
#pragma GCC unroll 4
      for (int v = 0; v < NV; ++v) acc[r][v] = _mm256_fmadd_ps(av, bv[v], acc[r][v]);
    }
    a += cs;
    b += ldb;
  }

  if (t.relu) {
    // max(x, 0) returns its second operand for NaN and for -0, i.e. exactly x > 0 ? x : 0
    const __m256 zero = _mm256_setzero_ps();
#pragma GCC unroll 8
    for (int r = 0; r < MR; ++r)
#pragma GCC unroll 4
      for (int v = 0; v < NV; ++v) acc[r][v] = _mm256_max_ps(acc[r][v], zero);
  }
#pragma GCC unroll 8
  for (int r = 0; r < MR; ++r)
#pragma GCC unroll 4
    for (int v = 0; v < NV; ++v)
      store(c + r * ldc + v * kW, t.last, TAIL && v == NV - 1, acc[r][v]);
}

using TileFn = void (*)(const Tile&) noexcept;

template <int MR>
constexpr TileFn pick_nv(int nv, bool tail) {
  if (nv == 1) return tail ? tile<MR, 1, true> : tile<MR, 1, false>;
  return tail ? tile<MR, 2, true> : tile<MR, 2, false>;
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

void gemm_avx2(const GemmArgs& g) {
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
        t.last = tail_mask(cols - (nv - 1) * kW);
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
      tanh_avx2(static_cast<std::size_t>(g.n), row, row);
    }
}

// Column sums, 8 ymm (64 columns) per pass over the rows; each lane adds its rows in order.
template <int NV, bool TAIL>
void colsum_block(int rows, const float* x, std::ptrdiff_t ldx, float* out, bool accumulate,
                  __m256i last) noexcept {
  __m256 acc[NV];
#pragma GCC unroll 8
  for (int v = 0; v < NV; ++v)
    acc[v] = accumulate ? load(out + v * kW, last, TAIL && v == NV - 1) : _mm256_setzero_ps();
  for (int r = 0; r < rows; ++r) {
    const float* xr = x + r * ldx;
#pragma GCC unroll 8
    for (int v = 0; v < NV; ++v)
      acc[v] = _mm256_add_ps(acc[v], load(xr + v * kW, last, TAIL && v == NV - 1));
  }
#pragma GCC unroll 8
  for (int v = 0; v < NV; ++v) store(out + v * kW, last, TAIL && v == NV - 1, acc[v]);
}

template <int NV>
void colsum_nv(int rows, const float* x, std::ptrdiff_t ldx, float* out, bool accumulate,
               int cols) noexcept {
  const __m256i last = tail_mask(cols - (NV - 1) * kW);
  if (cols % kW == 0)
    colsum_block<NV, false>(rows, x, ldx, out, accumulate, last);
  else
    colsum_block<NV, true>(rows, x, ldx, out, accumulate, last);
}

void colsum_avx2(int rows, int n, const float* x, std::ptrdiff_t ldx, float* out, bool accumulate) {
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

__m256i mask_for(std::size_t left) noexcept {
  return tail_mask(left >= static_cast<std::size_t>(kW) ? kW : static_cast<int>(left));
}

void act_backward_avx2(Act act, std::size_t count, const float* y, const float* dy, float* dz) {
  const __m256 zero = _mm256_setzero_ps(), one = _mm256_set1_ps(1.0f);
  for (std::size_t i = 0; i < count; i += kW) {
    const __m256i k = mask_for(count - i);
    const __m256 d = _mm256_maskload_ps(dy + i, k);
    __m256 r = d;
    if (act == Act::relu) {
      // y > 0 ? dy : 0 (ordered compare: NaN y gives 0, as in the reference)
      r = _mm256_and_ps(_mm256_cmp_ps(_mm256_maskload_ps(y + i, k), zero, _CMP_GT_OQ), d);
    } else if (act == Act::tanh) {
      const __m256 yy = _mm256_maskload_ps(y + i, k);
      r = _mm256_mul_ps(d, _mm256_fnmadd_ps(yy, yy, one));  // fnmadd(y, y, 1) = fma(-y, y, 1)
    }
    _mm256_maskstore_ps(dz + i, k, r);
  }
}

void adam_avx2(std::size_t count, float* param, const float* grad, float* m, float* v,
               const AdamArgs& args) {
  const __m256 b1 = _mm256_set1_ps(args.beta1), c1 = _mm256_set1_ps(1.0f - args.beta1);
  const __m256 b2 = _mm256_set1_ps(args.beta2), c2 = _mm256_set1_ps(1.0f - args.beta2);
  const __m256 eps = _mm256_set1_ps(args.eps), step = _mm256_set1_ps(args.step_size);
  const __m256 bc2 = _mm256_set1_ps(args.sqrt_bc2);
  for (std::size_t i = 0; i < count; i += kW) {
    const __m256i k = mask_for(count - i);
    const __m256 g = _mm256_maskload_ps(grad + i, k);
    const __m256 mi =
        _mm256_add_ps(_mm256_mul_ps(b1, _mm256_maskload_ps(m + i, k)), _mm256_mul_ps(c1, g));
    const __m256 vi = _mm256_add_ps(_mm256_mul_ps(b2, _mm256_maskload_ps(v + i, k)),
                                    _mm256_mul_ps(_mm256_mul_ps(c2, g), g));
    const __m256 denom = _mm256_add_ps(_mm256_div_ps(_mm256_sqrt_ps(vi), bc2), eps);
    const __m256 p = _mm256_sub_ps(_mm256_maskload_ps(param + i, k),
                                   _mm256_mul_ps(step, _mm256_div_ps(mi, denom)));
    _mm256_maskstore_ps(m + i, k, mi);
    _mm256_maskstore_ps(v + i, k, vi);
    _mm256_maskstore_ps(param + i, k, p);
  }
}

}  // namespace

void fill_dense_avx2(KernelTable& t) {
  t.gemm = gemm_avx2;
  t.colsum = colsum_avx2;
  t.act_backward = act_backward_avx2;
  t.adam = adam_avx2;
}

}  // namespace csro::kernels::detail
