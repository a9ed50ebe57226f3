// AVX2+FMA dense-layer and optimizer kernels. Every lane runs the reference's chain for its own
// output (vectorised across j, broadcast A[i,p], sequential in p; for N = 1 across i instead,
// one row of C per lane), so results equal kernels/ref bit for bit; see kernels/README.md
// "Dense kernels, Adam and the FMA policy".
//
// Only intrinsics and plain arithmetic here: an out-of-line std:: template instantiated in this
// TU would carry AVX2 code, and the linker may pick it for a caller in another TU.
#include <cstddef>
#include <immintrin.h>

#include "kernels/detail/parts.hpp"

namespace csro::kernels::detail {
namespace {

constexpr int kW = 8;   // floats per ymm
constexpr int kMr = 6;  // rows per micro-tile
constexpr int kNv = 2;  // ymm per micro-tile row: 6 x 2 = 12 accumulators + 2 B + 1 broadcast
// cache blocks: a K x 16 panel of B (16 KiB) stays in L1 for every tile of an M block, and the
// M x K block of A (192 KiB) in L2 for every panel
constexpr int kKc = 256;
constexpr int kMc = 192;
// the X^T form packs each 6-row tile of A once per block of this many columns of C
constexpr int kNc = 256;
// rows below a multiple of kMr (all of M when M < 6) run wide tiles across N instead, so that
// a 1-row product still keeps enough independent chains to cover the FMA latency
constexpr int wide_nv(int mr) {
  return mr == 1 ? 8 : mr <= 3 ? 4 : 2;
}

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
#pragma GCC unroll 8
      for (int v = 0; v < NV; ++v)
        acc[r][v] = load(t.c + r * t.ldc + v * kW, t.last, TAIL && v == NV - 1);
  } else if (t.bias) {
#pragma GCC unroll 8
    for (int v = 0; v < NV; ++v) {
      const __m256 bv = load(t.bias + v * kW, t.last, TAIL && v == NV - 1);
#pragma GCC unroll 8
      for (int r = 0; r < MR; ++r) acc[r][v] = bv;
    }
  } else {
#pragma GCC unroll 8
    for (int r = 0; r < MR; ++r)
#pragma GCC unroll 8
      for (int v = 0; v < NV; ++v) acc[r][v] = _mm256_setzero_ps();
  }

  const float* a = t.a;
  const float* b = t.b;
  // locals, so the stores below need not reload fields that a float store might alias
  const std::ptrdiff_t rs = t.rs, cs = t.cs, ldb = t.ldb, ldc = t.ldc;
  const int k = t.k;
  float* const c = t.c;
  for (int p = 0; p < k; ++p) {
    if constexpr (MR * NV + NV + 1 <= 16) {
      __m256 bv[NV];
#pragma GCC unroll 8
      for (int v = 0; v < NV; ++v) bv[v] = load(b + v * kW, t.last, TAIL && v == NV - 1);
#pragma GCC unroll 8
      for (int r = 0; r < MR; ++r) {
        const __m256 av = _mm256_broadcast_ss(a + r * rs);
#pragma GCC unroll 8
        for (int v = 0; v < NV; ++v) acc[r][v] = _mm256_fmadd_ps(av, bv[v], acc[r][v]);
      }
    } else {
      // too many B vectors to hold at once: keep the MR broadcasts instead
      __m256 av[MR];
#pragma GCC unroll 8
      for (int r = 0; r < MR; ++r) av[r] = _mm256_broadcast_ss(a + r * rs);
#pragma GCC unroll 8
      for (int v = 0; v < NV; ++v) {
        const __m256 bv = load(b + v * kW, t.last, TAIL && v == NV - 1);
#pragma GCC unroll 8
        for (int r = 0; r < MR; ++r) acc[r][v] = _mm256_fmadd_ps(av[r], bv, acc[r][v]);
      }
    }
    a += cs;
    b += ldb;
  }

  if (t.relu) {
    // max(x, 0) returns its second operand for NaN and for -0, i.e. exactly x > 0 ? x : 0
    const __m256 zero = _mm256_setzero_ps();
#pragma GCC unroll 8
    for (int r = 0; r < MR; ++r)
#pragma GCC unroll 8
      for (int v = 0; v < NV; ++v) acc[r][v] = _mm256_max_ps(acc[r][v], zero);
  }
#pragma GCC unroll 8
  for (int r = 0; r < MR; ++r)
#pragma GCC unroll 8
    for (int v = 0; v < NV; ++v)
      store(c + r * ldc + v * kW, t.last, TAIL && v == NV - 1, acc[r][v]);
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
  const __m256i six = tail_mask(kMr);
  for (int p = 0; p < kc; ++p) _mm256_storeu_ps(buf + p * kMr, _mm256_maskload_ps(a + p * cs, six));
}

// C[i,0] with a row stride: contiguous when ldc == 1, else through a small buffer
inline __m256 load_col(const float* c, std::ptrdiff_t ldc, int n, __m256i m) noexcept {
  if (ldc == 1) return _mm256_maskload_ps(c, m);
  alignas(32) float tmp[kW] = {};
  for (int l = 0; l < n; ++l) tmp[l] = c[l * ldc];
  return _mm256_load_ps(tmp);
}

inline void store_col(float* c, std::ptrdiff_t ldc, int n, __m256i m, __m256 x) noexcept {
  if (ldc == 1) {
    _mm256_maskstore_ps(c, m, x);
    return;
  }
  alignas(32) float tmp[kW];
  _mm256_store_ps(tmp, x);
  for (int l = 0; l < n; ++l) c[l * ldc] = tmp[l];
}

// N = 1, X^T form (a_row_stride 1, the weight gradient of a 1-output layer): 8 consecutive
// outputs C[i,0] per ymm, B[p,0] broadcast. Still one chain per output, in p order. The last
// vector is masked by `last` (possibly full). rows = 8 * (NV - 1) + lanes of last.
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
  __m256i last;
};

template <int NV>
void col_tile(const ColTile& t) noexcept {
  const __m256i full = tail_mask(kW);
  __m256 acc[NV];
#pragma GCC unroll 8
  for (int v = 0; v < NV; ++v) {
    const __m256i m = v == NV - 1 ? t.last : full;
    const int n = v == NV - 1 ? t.rows - v * kW : kW;
    acc[v] = t.load_c ? load_col(t.c + v * kW * t.ldc, t.ldc, n, m)
                      : _mm256_and_ps(_mm256_castsi256_ps(m), _mm256_set1_ps(t.init));
  }
  const float* a = t.a;
  const float* b = t.b;
  const std::ptrdiff_t cs = t.cs, ldb = t.ldb;
  const int k = t.k;
  const __m256i last = t.last;
  for (int p = 0; p < k; ++p) {
    const __m256 bv = _mm256_broadcast_ss(b);
#pragma GCC unroll 8
    for (int v = 0; v < NV; ++v) {
      const __m256 av =
          v == NV - 1 ? _mm256_maskload_ps(a + v * kW, last) : _mm256_loadu_ps(a + v * kW);
      acc[v] = _mm256_fmadd_ps(av, bv, acc[v]);
    }
    a += cs;
    b += ldb;
  }
  const __m256 zero = _mm256_setzero_ps();
#pragma GCC unroll 8
  for (int v = 0; v < NV; ++v) {
    if (t.relu) acc[v] = _mm256_max_ps(acc[v], zero);
    const __m256i m = v == NV - 1 ? t.last : full;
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
  constexpr int kCv = 12;  // ymm per pass: 96 outputs, 12 chains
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

// 8x8 transpose in registers: r[i] lane j -> r[j] lane i
inline void transpose8(__m256 r[8]) noexcept {
  __m256 t[8], u[8];
#pragma GCC unroll 4
  for (int i = 0; i < 4; ++i) {
    t[2 * i] = _mm256_unpacklo_ps(r[2 * i], r[2 * i + 1]);
    t[2 * i + 1] = _mm256_unpackhi_ps(r[2 * i], r[2 * i + 1]);
  }
#pragma GCC unroll 2
  for (int q = 0; q < 2; ++q) {  // rows 4q..4q+3: u[4q + j] holds columns j, j + 4
    u[4 * q] = _mm256_shuffle_ps(t[4 * q], t[4 * q + 2], 0x44);
    u[4 * q + 1] = _mm256_shuffle_ps(t[4 * q], t[4 * q + 2], 0xEE);
    u[4 * q + 2] = _mm256_shuffle_ps(t[4 * q + 1], t[4 * q + 3], 0x44);
    u[4 * q + 3] = _mm256_shuffle_ps(t[4 * q + 1], t[4 * q + 3], 0xEE);
  }
#pragma GCC unroll 4
  for (int j = 0; j < 4; ++j) {
    r[j] = _mm256_permute2f128_ps(u[j], u[4 + j], 0x20);
    r[j + 4] = _mm256_permute2f128_ps(u[j], u[4 + j], 0x31);
  }
}

// N = 1, forward form (a_col_stride 1): each output is a dot product over a row of A. RV vectors
// of 8 rows each hold one chain per row; every block of 8 p is loaded row-wise and transposed
// in registers, so lane l of the vector for p is A[i0 + l, p], and the chain runs in p order.
template <int RV>
void row_tile(const float* a, std::ptrdiff_t rs, const float* b, std::ptrdiff_t ldb, float* c,
              std::ptrdiff_t ldc, int k, int rows, float init, bool load_c, bool relu) noexcept {
  __m256 acc[RV];
#pragma GCC unroll 4
  for (int v = 0; v < RV; ++v) {
    const int n = rows - v * kW < kW ? rows - v * kW : kW;
    const __m256i m = tail_mask(n);
    acc[v] = load_c ? load_col(c + v * kW * ldc, ldc, n, m)
                    : _mm256_and_ps(_mm256_castsi256_ps(m), _mm256_set1_ps(init));
  }
  for (int p0 = 0; p0 < k; p0 += kW) {
    const int kt = k - p0 < kW ? k - p0 : kW;
    const __m256i km = tail_mask(kt);
#pragma GCC unroll 4
    for (int v = 0; v < RV; ++v) {
      __m256 r[8];
      const int n = rows - v * kW < kW ? rows - v * kW : kW;
#pragma GCC unroll 8
      for (int l = 0; l < kW; ++l)
        r[l] = l < n ? _mm256_maskload_ps(a + (v * kW + l) * rs + p0, km) : _mm256_setzero_ps();
      transpose8(r);
      if (kt == kW) {
#pragma GCC unroll 8
        for (int q = 0; q < kW; ++q)
          acc[v] = _mm256_fmadd_ps(r[q], _mm256_broadcast_ss(b + (p0 + q) * ldb), acc[v]);
      } else {
        alignas(32) float buf[kW * kW];
#pragma GCC unroll 8
        for (int q = 0; q < kW; ++q) _mm256_store_ps(buf + q * kW, r[q]);
        for (int q = 0; q < kt; ++q)
          acc[v] = _mm256_fmadd_ps(_mm256_load_ps(buf + q * kW),
                                   _mm256_broadcast_ss(b + (p0 + q) * ldb), acc[v]);
      }
    }
  }
  const __m256 zero = _mm256_setzero_ps();
#pragma GCC unroll 4
  for (int v = 0; v < RV; ++v) {
    if (relu) acc[v] = _mm256_max_ps(acc[v], zero);
    const int n = rows - v * kW < kW ? rows - v * kW : kW;
    store_col(c + v * kW * ldc, ldc, n, tail_mask(n), acc[v]);
  }
}

void gemm_n1_rows(const GemmArgs& g) noexcept {
  constexpr int kRv = 4;  // 32 rows, 4 chains, while the transposes of the next vector proceed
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

void gemm_avx2(const GemmArgs& g) {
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
    alignas(32) float packed[kMr * kKc + 8];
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
        t.last = tail_mask(cols - (cols - 1) / kW * kW);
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

constinit const DenseKernels dense_avx2{
    .gemm = gemm_avx2,
    .colsum = colsum_avx2,
    .act_backward = act_backward_avx2,
    .adam = adam_avx2,
};

}  // namespace csro::kernels::detail
