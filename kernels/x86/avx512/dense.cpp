// AVX-512 dense-layer and optimizer kernels. Every lane runs the reference's chain for its own
// output (vectorised across j, broadcast A[i,p], sequential in p; for N = 1 across i instead,
// one row of C per lane), so results equal kernels/ref bit for bit; see kernels/README.md
// "Dense kernels, Adam and the FMA policy".
//
// Only intrinsics and plain arithmetic here: an out-of-line std:: template instantiated in this
// TU would carry AVX-512 code, and the linker may pick it for a caller in another TU.
#include <cstddef>
#include <immintrin.h>

#include "kernels/detail/parts.hpp"

namespace csro::kernels::detail {
namespace {

constexpr int kW = 16;  // floats per zmm
constexpr int kMr = 6;  // rows per micro-tile
constexpr int kNv = 4;  // zmm per micro-tile row: 6 x 4 = 24 accumulators of 32 registers
// cache blocks: a K x 64 panel of B (64 KiB) is reused by every tile of an M block, and the
// M x K block of A (192 KiB) by every panel; both stay in L2
constexpr int kKc = 256;
constexpr int kMc = 192;
// the X^T form packs each 6-row tile of A once per block of this many columns of C
constexpr int kNc = 256;
// rows below a multiple of kMr (all of M when M < 6) run wide tiles across N instead, so that
// a 1-row product still keeps enough independent chains to cover the FMA latency
constexpr int wide_nv(int mr) {
  return mr == 1 ? 16 : mr <= 3 ? 8 : 4;
}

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
#pragma GCC unroll 16
      for (int v = 0; v < NV; ++v)
        acc[r][v] =
            _mm512_maskz_loadu_ps(TAIL && v == NV - 1 ? t.last : full, t.c + r * t.ldc + v * kW);
  } else if (t.bias) {
#pragma GCC unroll 16
    for (int v = 0; v < NV; ++v) {
      const __m512 bv = _mm512_maskz_loadu_ps(TAIL && v == NV - 1 ? t.last : full, t.bias + v * kW);
#pragma GCC unroll 8
      for (int r = 0; r < MR; ++r) acc[r][v] = bv;
    }
  } else {
#pragma GCC unroll 8
    for (int r = 0; r < MR; ++r)
#pragma GCC unroll 16
      for (int v = 0; v < NV; ++v) acc[r][v] = _mm512_setzero_ps();
  }

  const float* a = t.a;
  const float* b = t.b;
  // locals, so the stores below need not reload fields that a float store might alias
  const std::ptrdiff_t rs = t.rs, cs = t.cs, ldb = t.ldb, ldc = t.ldc;
  const int k = t.k;
  float* const c = t.c;
  for (int p = 0; p < k; ++p) {
    if constexpr (MR * NV + NV + 1 <= 32) {
      __m512 bv[NV];
#pragma GCC unroll 16
      for (int v = 0; v < NV; ++v)
        bv[v] = TAIL && v == NV - 1 ? _mm512_maskz_loadu_ps(t.last, b + v * kW)
                                    : _mm512_loadu_ps(b + v * kW);
#pragma GCC unroll 8
      for (int r = 0; r < MR; ++r) {
        const __m512 av = _mm512_set1_ps(a[r * rs]);
#pragma GCC unroll 16
        for (int v = 0; v < NV; ++v) acc[r][v] = _mm512_fmadd_ps(av, bv[v], acc[r][v]);
      }
    } else {
      // too many B vectors to hold at once: keep the MR broadcasts instead
      __m512 av[MR];
#pragma GCC unroll 8
      for (int r = 0; r < MR; ++r) av[r] = _mm512_set1_ps(a[r * rs]);
#pragma GCC unroll 16
      for (int v = 0; v < NV; ++v) {
        const __m512 bv = TAIL && v == NV - 1 ? _mm512_maskz_loadu_ps(t.last, b + v * kW)
                                              : _mm512_loadu_ps(b + v * kW);
#pragma GCC unroll 8
        for (int r = 0; r < MR; ++r) acc[r][v] = _mm512_fmadd_ps(av[r], bv, acc[r][v]);
      }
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
#pragma GCC unroll 16
      for (int v = 0; v < NV; ++v) acc[r][v] = _mm512_maskz_max_ps(full, acc[r][v], zero);
  }
#pragma GCC unroll 8
  for (int r = 0; r < MR; ++r)
#pragma GCC unroll 16
    for (int v = 0; v < NV; ++v) {
      float* dst = c + r * ldc + v * kW;
      if (TAIL && v == NV - 1)
        _mm512_mask_storeu_ps(dst, t.last, acc[r][v]);
      else
        _mm512_storeu_ps(dst, acc[r][v]);
    }
}

using TileFn = void (*)(const Tile&) noexcept;

// tile<MR, nv, tail> for nv in 1..NV
template <int MR, int NV>
TileFn pick_nv(int nv, bool tail) {
  if constexpr (NV > 1)
    if (nv < NV) return pick_nv<MR, NV - 1>(nv, tail);
  return tail ? tile<MR, NV, true> : tile<MR, NV, false>;
}

TileFn pick(int mr, int nv, bool tail) {
  switch (mr) {
    case 1:
      return pick_nv<1, wide_nv(1)>(nv, tail);
    case 2:
      return pick_nv<2, wide_nv(2)>(nv, tail);
    case 3:
      return pick_nv<3, wide_nv(3)>(nv, tail);
    case 4:
      return pick_nv<4, wide_nv(4)>(nv, tail);
    case 5:
      return pick_nv<5, wide_nv(5)>(nv, tail);
    default:
      return pick_nv<6, kNv>(nv, tail);
  }
}

// Copies A[i0 + r, p] (r < kMr, p < kc) of the X^T form (a_row_stride 1) to buf[p * kMr + r]:
// the tile then reads 24 contiguous bytes per p instead of one line per p at stride ld_x, which
// alias in L1. Copying is exact. buf needs kc * kMr + 2 floats (each store writes 8).
void pack_rows_t(const float* a, std::ptrdiff_t cs, int kc, float* buf) noexcept {
  const __mmask8 six = 0x3F;
  for (int p = 0; p < kc; ++p)
    _mm256_storeu_ps(buf + p * kMr, _mm256_maskz_loadu_ps(six, a + p * cs));
}

// N = 1, X^T form (a_row_stride 1, the weight gradient of a 1-output layer): 16 consecutive
// outputs C[i,0] per zmm, B[p,0] broadcast. Still one chain per output, in p order. The last
// vector is masked by `last` (possibly full). rows = 16 * (NV - 1) + popcount(last).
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
  __mmask16 last;
};

// C[i,0] with a row stride: contiguous when ldc == 1, else through a small buffer
inline __m512 load_col(const float* c, std::ptrdiff_t ldc, int n, __mmask16 m) noexcept {
  if (ldc == 1) return _mm512_maskz_loadu_ps(m, c);
  alignas(64) float tmp[kW] = {};
  for (int l = 0; l < n; ++l) tmp[l] = c[l * ldc];
  return _mm512_load_ps(tmp);
}

inline void store_col(float* c, std::ptrdiff_t ldc, int n, __mmask16 m, __m512 x) noexcept {
  if (ldc == 1) {
    _mm512_mask_storeu_ps(c, m, x);
    return;
  }
  alignas(64) float tmp[kW];
  _mm512_store_ps(tmp, x);
  for (int l = 0; l < n; ++l) c[l * ldc] = tmp[l];
}

template <int NV>
void col_tile(const ColTile& t) noexcept {
  const __mmask16 full = 0xFFFF;
  __m512 acc[NV];
#pragma GCC unroll 16
  for (int v = 0; v < NV; ++v) {
    const __mmask16 m = v == NV - 1 ? t.last : full;
    const int n = v == NV - 1 ? t.rows - v * kW : kW;
    acc[v] = t.load_c ? load_col(t.c + v * kW * t.ldc, t.ldc, n, m)
                      : _mm512_maskz_mov_ps(m, _mm512_set1_ps(t.init));
  }
  const float* a = t.a;
  const float* b = t.b;
  const std::ptrdiff_t cs = t.cs, ldb = t.ldb;
  const int k = t.k;
  const __mmask16 last = t.last;
  for (int p = 0; p < k; ++p) {
    const __m512 bv = _mm512_set1_ps(*b);
#pragma GCC unroll 16
    for (int v = 0; v < NV; ++v) {
      const __m512 av =
          v == NV - 1 ? _mm512_maskz_loadu_ps(last, a + v * kW) : _mm512_loadu_ps(a + v * kW);
      acc[v] = _mm512_fmadd_ps(av, bv, acc[v]);
    }
    a += cs;
    b += ldb;
  }
  const __m512 zero = _mm512_setzero_ps();
#pragma GCC unroll 16
  for (int v = 0; v < NV; ++v) {
    if (t.relu) acc[v] = _mm512_maskz_max_ps(full, acc[v], zero);
    const __mmask16 m = v == NV - 1 ? t.last : full;
    const int n = v == NV - 1 ? t.rows - v * kW : kW;
    store_col(t.c + v * kW * t.ldc, t.ldc, n, m, acc[v]);
  }
}

using ColTileFn = void (*)(const ColTile&) noexcept;

template <int NV>
ColTileFn pick_col(int nv) {
  if constexpr (NV > 1)
    if (nv < NV) return pick_col<NV - 1>(nv);
  return col_tile<NV>;
}

void gemm_n1_t(const GemmArgs& g) noexcept {
  constexpr int kCv = 16;  // zmm per pass: 256 outputs, 16 chains
  ColTile t{};
  t.cs = g.a_col_stride;
  t.b = g.b;
  t.ldb = g.ldb;
  t.ldc = g.ldc;
  t.k = g.k;
  t.init = g.bias ? g.bias[0] : 0.0f;
  t.load_c = g.accumulate;
  t.relu = g.act == Act::relu;
  for (int i0 = 0; i0 < g.m; i0 += kCv * kW) {
    const int rows = g.m - i0 < kCv * kW ? g.m - i0 : kCv * kW;
    const int nv = (rows + kW - 1) / kW;
    t.rows = rows;
    t.last = tail_mask(rows - (nv - 1) * kW);
    t.a = g.a + i0;
    t.c = g.c + i0 * g.ldc;
    pick_col<kCv>(nv)(t);
  }
}

// 16x16 transpose in registers: r[i] lane j -> r[j] lane i (full-mask maskz forms for the same
// GCC 12 warning as max/sqrt)
inline void transpose16(__m512 r[16]) noexcept {
  const __mmask16 f = 0xFFFF;
  const __mmask8 f8 = 0xFF;
  __m512 t[16], u[16];
#pragma GCC unroll 8
  for (int i = 0; i < 8; ++i) {
    t[2 * i] = _mm512_maskz_unpacklo_ps(f, r[2 * i], r[2 * i + 1]);
    t[2 * i + 1] = _mm512_maskz_unpackhi_ps(f, r[2 * i], r[2 * i + 1]);
  }
#pragma GCC unroll 4
  for (int q = 0; q < 4; ++q) {  // rows 4q..4q+3: u[4q + j] holds columns 4L + j in lane L
    const __m512d t0 = _mm512_castps_pd(t[4 * q]), t1 = _mm512_castps_pd(t[4 * q + 1]);
    const __m512d t2 = _mm512_castps_pd(t[4 * q + 2]), t3 = _mm512_castps_pd(t[4 * q + 3]);
    u[4 * q] = _mm512_castpd_ps(_mm512_maskz_unpacklo_pd(f8, t0, t2));
    u[4 * q + 1] = _mm512_castpd_ps(_mm512_maskz_unpackhi_pd(f8, t0, t2));
    u[4 * q + 2] = _mm512_castpd_ps(_mm512_maskz_unpacklo_pd(f8, t1, t3));
    u[4 * q + 3] = _mm512_castpd_ps(_mm512_maskz_unpackhi_pd(f8, t1, t3));
  }
#pragma GCC unroll 4
  for (int j = 0; j < 4; ++j) {
    const __m512 lo = _mm512_maskz_shuffle_f32x4(f, u[j], u[4 + j], 0x88);
    const __m512 hi = _mm512_maskz_shuffle_f32x4(f, u[j], u[4 + j], 0xDD);
    const __m512 lo2 = _mm512_maskz_shuffle_f32x4(f, u[8 + j], u[12 + j], 0x88);
    const __m512 hi2 = _mm512_maskz_shuffle_f32x4(f, u[8 + j], u[12 + j], 0xDD);
    r[j] = _mm512_maskz_shuffle_f32x4(f, lo, lo2, 0x88);
    r[j + 8] = _mm512_maskz_shuffle_f32x4(f, lo, lo2, 0xDD);
    r[j + 4] = _mm512_maskz_shuffle_f32x4(f, hi, hi2, 0x88);
    r[j + 12] = _mm512_maskz_shuffle_f32x4(f, hi, hi2, 0xDD);
  }
}

// N = 1, forward form (a_col_stride 1): each output is a dot product over a row of A. RV vectors
// of 16 rows each hold one chain per row; every block of 16 p is loaded row-wise and transposed
// in registers, so lane l of the vector for p is A[i0 + l, p], and the chain runs in p order.
template <int RV>
void row_tile(const float* a, std::ptrdiff_t rs, const float* b, std::ptrdiff_t ldb, float* c,
              std::ptrdiff_t ldc, int k, int rows, float init, bool load_c, bool relu) noexcept {
  const __mmask16 full = 0xFFFF;
  __m512 acc[RV];
#pragma GCC unroll 4
  for (int v = 0; v < RV; ++v) {
    const int n = rows - v * kW < kW ? rows - v * kW : kW;
    const __mmask16 m = n == kW ? full : tail_mask(n);
    acc[v] = load_c ? load_col(c + v * kW * ldc, ldc, n, m)
                    : _mm512_maskz_mov_ps(m, _mm512_set1_ps(init));
  }
  for (int p0 = 0; p0 < k; p0 += kW) {
    const int kt = k - p0 < kW ? k - p0 : kW;
    const __mmask16 km = kt == kW ? full : tail_mask(kt);
#pragma GCC unroll 4
    for (int v = 0; v < RV; ++v) {
      __m512 r[16];
      const int n = rows - v * kW < kW ? rows - v * kW : kW;
#pragma GCC unroll 16
      for (int l = 0; l < kW; ++l)
        r[l] = l < n ? _mm512_maskz_loadu_ps(km, a + (v * kW + l) * rs + p0) : _mm512_setzero_ps();
      transpose16(r);
      if (kt == kW) {
#pragma GCC unroll 16
        for (int q = 0; q < kW; ++q)
          acc[v] = _mm512_fmadd_ps(r[q], _mm512_set1_ps(b[(p0 + q) * ldb]), acc[v]);
      } else {
        alignas(64) float buf[kW * kW];
#pragma GCC unroll 16
        for (int q = 0; q < kW; ++q) _mm512_store_ps(buf + q * kW, r[q]);
        for (int q = 0; q < kt; ++q)
          acc[v] = _mm512_fmadd_ps(_mm512_load_ps(buf + q * kW), _mm512_set1_ps(b[(p0 + q) * ldb]),
                                   acc[v]);
      }
    }
  }
  const __m512 zero = _mm512_setzero_ps();
#pragma GCC unroll 4
  for (int v = 0; v < RV; ++v) {
    if (relu) acc[v] = _mm512_maskz_max_ps(full, acc[v], zero);
    const int n = rows - v * kW < kW ? rows - v * kW : kW;
    store_col(c + v * kW * ldc, ldc, n, n == kW ? full : tail_mask(n), acc[v]);
  }
}

void gemm_n1_rows(const GemmArgs& g) noexcept {
  constexpr int kRv = 4;  // 64 rows, 4 chains, while the transposes of the next vector proceed
  const float init = g.bias ? g.bias[0] : 0.0f;
  const bool relu = g.act == Act::relu;
  for (int i0 = 0; i0 < g.m; i0 += kRv * kW) {
    const int rows = g.m - i0 < kRv * kW ? g.m - i0 : kRv * kW;
    const float* a = g.a + i0 * g.a_row_stride;
    float* c = g.c + i0 * g.ldc;
    switch ((rows + kW - 1) / kW) {
      case 1:
        row_tile<1>(a, g.a_row_stride, g.b, g.ldb, c, g.ldc, g.k, rows, init, g.accumulate, relu);
        break;
      case 2:
        row_tile<2>(a, g.a_row_stride, g.b, g.ldb, c, g.ldc, g.k, rows, init, g.accumulate, relu);
        break;
      case 3:
        row_tile<3>(a, g.a_row_stride, g.b, g.ldb, c, g.ldc, g.k, rows, init, g.accumulate, relu);
        break;
      default:
        row_tile<4>(a, g.a_row_stride, g.b, g.ldb, c, g.ldc, g.k, rows, init, g.accumulate, relu);
        break;
    }
  }
}

void gemm_avx512(const GemmArgs& g) {
  if (g.m <= 0 || g.n <= 0) return;
  const bool xt = g.a_row_stride == 1 && g.a_col_stride != 1;  // A = X^T by strides
  if (g.n == 1 && g.k > 0 && (xt || g.a_col_stride == 1)) {
    // N = 1: one lane per output row instead of one lane of a whole zmm
    if (xt)
      gemm_n1_t(g);
    else
      gemm_n1_rows(g);
  } else {
    // K blocks: the accumulator goes through C between blocks, which is exact (a float stored
    // and reloaded), so each output is still one sequential chain over p. M and N blocks only
    // choose which outputs are computed when.
    const int m_main = g.m - g.m % kMr;  // 6-row tiles; the rest run wide tiles across N
    alignas(64) float packed[kMr * kKc + 8];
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
      const float* a_k = g.a + static_cast<std::ptrdiff_t>(k0) * g.a_col_stride;
      const float* b_k = g.b + static_cast<std::ptrdiff_t>(k0) * g.ldb;
      auto set_cols = [&](int j0, int cols) {
        t.last = cols % kW != 0 ? tail_mask(cols % kW) : static_cast<__mmask16>(0xFFFF);
        t.bias = bias ? bias + j0 : nullptr;
        t.b = b_k + j0;
      };
      if (xt) {
        // pack each tile's A once per kNc columns of C; the tile then walks the panels
        Tile tp = t;
        tp.rs = 1;
        tp.cs = kMr;
        tp.a = packed;
        for (int jc = 0; jc < g.n; jc += kNc) {
          const int jc_end = g.n - jc < kNc ? g.n : jc + kNc;
          for (int i0 = 0; i0 < m_main; i0 += kMr) {
            pack_rows_t(a_k + i0, g.a_col_stride, kc, packed);
            for (int j0 = jc; j0 < jc_end; j0 += kNv * kW) {
              const int cols = jc_end - j0 < kNv * kW ? jc_end - j0 : kNv * kW;
              set_cols(j0, cols);
              tp.last = t.last;
              tp.bias = t.bias;
              tp.b = t.b;
              tp.c = g.c + i0 * g.ldc + j0;
              pick(kMr, (cols + kW - 1) / kW, cols % kW != 0)(tp);
            }
          }
        }
      } else {
        for (int ic = 0; ic < m_main; ic += kMc) {
          const int i_end = m_main - ic < kMc ? m_main : ic + kMc;
          for (int j0 = 0; j0 < g.n; j0 += kNv * kW) {
            const int cols = g.n - j0 < kNv * kW ? g.n - j0 : kNv * kW;
            set_cols(j0, cols);
            const TileFn fn = pick(kMr, (cols + kW - 1) / kW, cols % kW != 0);
            for (int i0 = ic; i0 < i_end; i0 += kMr) {
              t.a = a_k + i0 * g.a_row_stride;
              t.c = g.c + i0 * g.ldc + j0;
              fn(t);
            }
          }
        }
      }
      if (m_main < g.m) {
        const int rows = g.m - m_main, step = wide_nv(rows) * kW;
        t.a = a_k + m_main * g.a_row_stride;
        for (int j0 = 0; j0 < g.n; j0 += step) {
          const int cols = g.n - j0 < step ? g.n - j0 : step;
          set_cols(j0, cols);
          t.c = g.c + m_main * g.ldc + j0;
          pick(rows, (cols + kW - 1) / kW, cols % kW != 0)(t);
        }
      }
      k0 += kc;
    } while (k0 < g.k);
  }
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

constinit const DenseKernels dense_avx512{
    .gemm = gemm_avx512,
    .colsum = colsum_avx512,
    .act_backward = act_backward_avx512,
    .adam = adam_avx512,
};

}  // namespace csro::kernels::detail
