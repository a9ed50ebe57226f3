// Shared transcendentals of csro_kernels, written once against the SIMD vocabulary (simd.hpp).
//
// Every variant (ref with VecF1, avx2 with VecF8, avx512 with VecF16) instantiates these same
// templates, so each lane runs the same IEEE op sequence and the variants agree bit for bit.
// The polynomials were fitted for this file (weighted Remez on the reduced interval, coefficients
// rounded to float; the fit's own residual is 3e-9 relative or less, far below float precision).
// Error bounds, measured against std:: in double over every 61st float of the range (max seen in
// brackets) and checked by tests/kernels/test_math_kernels.cpp on a denser grid of its own:
//
//   exp_v          x clamped to [-87.3, 88.7]; inside it, <= 1.5 ulp   [0.88]
//   log_v          x clamped to [FLT_MIN, FLT_MAX]; <= 1.5 ulp        [0.85]
//   tanh_v         <= 2 ulp and <= 1e-7 absolute                        [1.48 ulp near |x| = 0.56]
//   log1p_v        y > -1: <= 3 ulp                                     [2.37]
//   softplus_v     x >= -87.3: <= 3.5 ulp [2.73]; below, 0 <= result <= 1.3e-38 (exp's clamp)
//   log_sigmoid_v  = -softplus_v(-x), the same bounds mirrored
//   sigmoid_v      x >= -87.3: <= 3 ulp [2.33]; below, 0 <= result <= 1.3e-38
// exp, log, tanh and sigmoid are monotone non-decreasing; softplus and log_sigmoid are sums of
// two rounded terms and may dip by one ulp where one term steps (seen near x = 0).
// Every finite input gives a finite output; NaN inputs give finite garbage (the clamps map NaN
// to a bound), except log1p_v(+inf or NaN) = NaN, which softplus never passes it.
#pragma once

#include <cfloat>
#include <cstddef>
#include <cstdint>

#include "kernels/kernels.hpp"
#include "kernels/simd.hpp"

namespace csro::kernels::simd {
inline namespace CSRO_SIMD_ABI {

// exp(x): x = n ln2 + r (Cody-Waite, |r| <= ln2/2), exp(r) by a degree-6 polynomial, times 2^n
// built from exponent bits.
template <class V>
inline V exp_v(V x) noexcept {
  using I = typename V::I;
  x = min(max(x, V::set1(-87.3f)), V::set1(88.7f));
  // n = rint(x / ln2): adding 1.5 * 2^23 leaves n in the low mantissa bits
  const V shifter = V::set1(0x1.8p23f);
  const V t = fma(x, V::set1(0x1.715476p0f), shifter);
  const V n = t - shifter;
  const I ni = as_int(t) - as_int(shifter);
  // ln2_hi has 9 significant bits, so n * ln2_hi and x - n * ln2_hi are exact
  V r = fma(n, V::set1(-0x1.63p-1f), x);
  r = fma(n, V::set1(0x1.bd0106p-13f), r);  // -ln2_lo, ln2 = ln2_hi + ln2_lo
  V p = V::set1(0x1.6a241ap-10f);
  p = fma(p, r, V::set1(0x1.1239f2p-7f));
  p = fma(p, r, V::set1(0x1.5558f2p-5f));
  p = fma(p, r, V::set1(0x1.555492p-3f));
  p = fma(p, r, V::set1(0x1.fffffcp-2f));
  p = fma(p, r, V::set1(1.0f));
  p = fma(p, r, V::set1(1.0f));
  // 2^n as two factors: n spans [-126, 128] and neither 2^128 nor 2^-127 is a normal float
  const I h = sra<1>(ni);
  const V s1 = as_float(sll<23>(h + I::set1(127)));
  const V s2 = as_float(sll<23>(ni - h + I::set1(127)));
  return p * s1 * s2;
}

// log(x): x = 2^e m with m in [sqrt(1/2), sqrt(2)), log m = 2 atanh(s), s = (m-1)/(m+1),
// 2 atanh(s) = 2s + s^3 R(s^2) with R a fitted quadratic, rearranged around f = m - 1.
template <class V>
inline V log_v(V x) noexcept {
  using I = typename V::I;
  x = min(max(x, V::set1(FLT_MIN)), V::set1(FLT_MAX));
  const I bits = as_int(x);
  I e = srl<23>(bits) - I::set1(127);  // x > 0 and normal: no sign bit, biased exponent
  V m = as_float((bits & I::set1(0x007fffff)) | I::set1(0x3f800000));  // [1, 2)
  const auto high = ge(m, V::set1(0x1.6a09e6p0f));                     // m >= sqrt(2)
  m = select(high, m * V::set1(0.5f), m);
  e = select(high, e + I::set1(1), e);
  const V f = m - V::set1(1.0f);  // exact (Sterbenz)
  const V s = f / (m + V::set1(1.0f));
  const V z = s * s;
  V rz = V::set1(0x1.327374p-2f);
  rz = fma(rz, z, V::set1(0x1.995ac6p-2f));
  rz = fma(rz, z, V::set1(0x1.55557ap-1f));
  rz = rz * z;  // 2 atanh(s) - 2s = s rz
  // 2s = f - s f = f - hf + s hf with hf = f^2 / 2: the exact f carries the bulk, so the
  // rounding of s only touches the small correction
  const V hf = V::set1(0.5f) * f * f;
  const V log_m = f + fma(s, hf + rz, -hf);
  const V ef = to_float(e);
  // e * ln2 in two pieces, added smallest first
  return fma(ef, V::set1(0x1.62e430p-1f), fma(ef, V::set1(-0x1.05c610p-29f), log_m));
}

// tanh(x): odd polynomial below |x| = 0.55, 1 - 2/(exp(2|x|) + 1) with x's sign above
// (exp_v's clamp makes that exactly +-1 for |x| >= 9.1 and never inf).
template <class V>
inline V tanh_v(V x) noexcept {
  using I = typename V::I;
  const V ax = abs(x);
  const V w = ax * ax;
  V p = V::set1(-0x1.98de76p-8f);
  p = fma(p, w, V::set1(0x1.58fa72p-6f));
  p = fma(p, w, V::set1(-0x1.b92718p-5f));
  p = fma(p, w, V::set1(0x1.110d5ap-3f));
  p = fma(p, w, V::set1(-0x1.55554cp-2f));
  const V small = fma(ax * w, p, ax);
  const V e = exp_v(ax + ax);
  const V big = V::set1(1.0f) - V::set1(2.0f) / (e + V::set1(1.0f));
  // both branches on |x|, then x's sign bit: exactly odd, and tanh(-0) = -0
  const V t = select(lt(ax, V::set1(0.55f)), small, big);
  return as_float(as_int(t) | (as_int(x) & I::set1(INT32_MIN)));
}

// log(1 + y), accurate for tiny y: with u = 1 + y rounded, log(u) * y / (u - 1) cancels the
// rounding of u to first order.
template <class V>
inline V log1p_v(V y) noexcept {
  const V u = V::set1(1.0f) + y;
  const V d = u - V::set1(1.0f);
  const V r = log_v(u) * (y / d);
  return select(eq(d, V::zero()), y, r);
}

// softplus(x) = log(1 + e^x) = max(x, 0) + log1p(exp(-|x|))
template <class V>
inline V softplus_v(V x) noexcept {
  return max(x, V::zero()) + log1p_v(exp_v(-abs(x)));
}

// log(sigmoid(x)) = -softplus(-x)
template <class V>
inline V log_sigmoid_v(V x) noexcept {
  return -softplus_v(-x);
}

// sigmoid(x) = 1 / (1 + e^-x) for x >= 0 and e^x / (1 + e^x) below: exp never overflows
template <class V>
inline V sigmoid_v(V x) noexcept {
  const V e = exp_v(-abs(x));
  const V num = select(ge(x, V::zero()), V::set1(1.0f), e);
  return num / (V::set1(1.0f) + e);
}

// ---- loss kernel bodies for the SIMD variants
// ----------------------------------------------------- Instantiated by
// kernels/x86/{avx2,avx512}/math.cpp; kernels/ref/math.cpp holds the readable scalar reference with
// the same op order. Elementwise work runs W outputs at a time with a masked tail; the reductions
// across outputs (logp over dims, CLUB's totals over d, FOCAL's sum over d of one pair) go through
// a small buffer and are added in scalar, in the reference order. Only builtins and vocabulary ops
// here: no inline std:: helpers, see the ODR note in simd.hpp.
namespace loss {

inline constexpr float kHalfLog2Pi = 0.918938533204672742f;  // log(2 pi) / 2
inline constexpr float kTanhLogEps = 1e-6f;                  // rlkit TanhNormal

template <class V>
inline V load_n(const float* p, std::size_t n) noexcept {
  return n == static_cast<std::size_t>(V::W) ? V::loadu(p) : V::loadu_partial(p, n);
}
template <class V>
inline void store_n(V v, float* p, std::size_t n) noexcept {
  if (n == static_cast<std::size_t>(V::W))
    v.storeu(p);
  else
    v.storeu_partial(p, n);
}
inline std::size_t take(std::size_t w, std::size_t left) noexcept {
  return left < w ? left : w;
}

template <class V>
void tanh_gaussian_forward(int rows, int dim, const float* mean, const float* log_std,
                           const float* eps, float* u, float* a, float* logp) noexcept {
  constexpr std::size_t W = V::W;
  const std::size_t total = static_cast<std::size_t>(rows) * static_cast<std::size_t>(dim);
  for (int r = 0; r < rows; ++r) logp[r] = 0.0f;
  float buf[W];
  std::size_t r = 0;
  int d = 0;
  for (std::size_t i = 0; i < total; i += W) {
    const std::size_t n = take(W, total - i);
    const V ls = load_n<V>(log_std + i, n), e = load_n<V>(eps + i, n);
    const V ui = fma(exp_v(ls), e, load_n<V>(mean + i, n));
    const V ai = tanh_v(ui);
    store_n(ui, u + i, n);
    store_n(ai, a + i, n);
    const V squash = log_v(fnma(ai, ai, V::set1(1.0f)) + V::set1(kTanhLogEps));
    const V term = V::set1(-0.5f) * e * e - ls - V::set1(kHalfLog2Pi) - squash;
    term.storeu(buf);
    // logp[r] += term in (row, dim) order, as the reference's running sum
    for (std::size_t k = 0; k < n; ++k) {
      logp[r] += buf[k];
      if (++d == dim) d = 0, ++r;
    }
  }
}

template <class V>
void tanh_gaussian_backward(int rows, int dim, const float* log_std, const float* eps,
                            const float* a, const float* grad_a, const float* grad_logp,
                            float* grad_mean, float* grad_log_std) noexcept {
  constexpr std::size_t W = V::W;
  const std::size_t total = static_cast<std::size_t>(rows) * static_cast<std::size_t>(dim);
  float glbuf[W] = {};
  std::size_t r = 0;
  int d = 0;
  for (std::size_t i = 0; i < total; i += W) {
    const std::size_t n = take(W, total - i);
    // dL/dlogp of each lane's row
    for (std::size_t k = 0; k < n; ++k) {
      glbuf[k] = grad_logp ? grad_logp[r] : 0.0f;
      if (++d == dim) d = 0, ++r;
    }
    const V gl = load_n<V>(glbuf, n);
    const V ai = load_n<V>(a + i, n);
    const V ga = grad_a ? load_n<V>(grad_a + i, n) : V::zero();
    const V om = fnma(ai, ai, V::set1(1.0f));
    const V dlogp_du = (ai + ai) * om / (om + V::set1(kTanhLogEps));
    const V gu = fma(ga, om, gl * dlogp_du);
    store_n(gu, grad_mean + i, n);
    const V gls = fma(gu * exp_v(load_n<V>(log_std + i, n)), load_n<V>(eps + i, n), -gl);
    store_n(gls, grad_log_std + i, n);
  }
}

template <class V>
void gaussian_nll_forward(std::size_t count, const float* e, const float* mu, const float* var,
                          float* nll) noexcept {
  constexpr std::size_t W = V::W;
  for (std::size_t i = 0; i < count; i += W) {
    const std::size_t n = take(W, count - i);
    const V d = load_n<V>(e + i, n) - load_n<V>(mu + i, n);
    const V v = load_n<V>(var + i, n);
    store_n(d * d / (v + v) + V::set1(0.5f) * log_v(v), nll + i, n);
  }
}

template <class V>
void gaussian_nll_backward(std::size_t count, const float* e, const float* mu, const float* var,
                           const float* grad, float* grad_mu, float* grad_var) noexcept {
  constexpr std::size_t W = V::W;
  for (std::size_t i = 0; i < count; i += W) {
    const std::size_t n = take(W, count - i);
    const V g = grad ? load_n<V>(grad + i, n) : V::set1(1.0f);
    const V ei = load_n<V>(e + i, n), mi = load_n<V>(mu + i, n), v = load_n<V>(var + i, n);
    const V d = ei - mi;
    store_n((mi - ei) / v * g, grad_mu + i, n);
    store_n(V::set1(0.5f) * (V::set1(1.0f) - d * d / v) / v * g, grad_var + i, n);
  }
}

// lanes run over latent dims d, rows sequentially per lane (see club_terms_ref)
template <class V>
void club_terms(int n, int dim, const float* e, const float* mu, const float* var, float scale,
                float* pos, float* neg, float* grad_e) noexcept {
  constexpr std::size_t W = V::W;
  if (n <= 0 || dim <= 0) {
    *pos = 0.0f;
    *neg = 0.0f;
    return;
  }
  const float inv_n = 1.0f / static_cast<float>(n);
  const float k_neg = static_cast<float>(2.0 / (double(n) * n * dim));
  const float k_pos = static_cast<float>(2.0 / (double(n) * dim));
  const std::size_t ld = static_cast<std::size_t>(dim);
  const V vinv_n = V::set1(inv_n), one = V::set1(1.0f);
  float pbuf[W], nbuf[W];
  float pos_sum = 0.0f, neg_sum = 0.0f;
  for (std::size_t d0 = 0; d0 < ld; d0 += W) {
    const std::size_t nl = take(W, ld - d0);
    V e1 = V::zero(), s1 = V::zero(), p = V::zero();
    for (int j = 0; j < n; ++j) {
      const std::size_t i = static_cast<std::size_t>(j) * ld + d0;
      const V ej = load_n<V>(e + i, nl);
      const V iv = one / load_n<V>(var + i, nl);
      const V diff = ej - load_n<V>(mu + i, nl);
      e1 = e1 + ej;
      s1 = s1 + iv;
      p = fma(diff * diff, iv, p);
    }
    e1 = e1 * vinv_n;
    V v2 = V::zero(), c1 = V::zero(), q = V::zero();
    for (int j = 0; j < n; ++j) {
      const std::size_t i = static_cast<std::size_t>(j) * ld + d0;
      const V iv = one / load_n<V>(var + i, nl);
      const V dev = load_n<V>(e + i, nl) - e1;
      const V c = e1 - load_n<V>(mu + i, nl);
      v2 = fma(dev, dev, v2);
      c1 = fma(c, iv, c1);
      q = fma(c * c, iv, q);
    }
    p.storeu(pbuf);
    fma(v2 * vinv_n, s1, q).storeu(nbuf);
    for (std::size_t k = 0; k < nl; ++k) {
      pos_sum += pbuf[k];
      neg_sum += nbuf[k];
    }
    if (grad_e) {
      const V vk_neg = V::set1(k_neg), vk_pos = V::set1(k_pos), vscale = V::set1(scale);
      for (int j = 0; j < n; ++j) {
        const std::size_t i = static_cast<std::size_t>(j) * ld + d0;
        const V ej = load_n<V>(e + i, nl);
        const V dneg = fma(ej - e1, s1, c1);
        const V dpos = (ej - load_n<V>(mu + i, nl)) / load_n<V>(var + i, nl);
        store_n((vk_neg * dneg - vk_pos * dpos) * vscale, grad_e + i, nl);
      }
    }
  }
  const float nd = static_cast<float>(n) * static_cast<float>(dim);
  *pos = pos_sum / nd;
  *neg = neg_sum / nd;
}

// pairs p < q in order; each pair's squared distance is summed over d in scalar order, its
// gradient update runs W dims at a time (see focal_loss_ref)
template <class V>
float focal_loss(int t, int dim, const float* z, const std::int32_t* task_ids, float scale,
                 float* grad_z) noexcept {
  constexpr std::size_t W = V::W;
  int n_pos = 0, n_neg = 0;
  for (int p = 0; p < t; ++p)
    for (int q = p + 1; q < t; ++q) (task_ids[p] == task_ids[q] ? n_pos : n_neg) += 1;
  const float pos_den = static_cast<float>(n_pos) + 1e-3f;
  const float neg_den = static_cast<float>(n_neg) + 1e-3f;
  const float two_over_dim = 2.0f / static_cast<float>(dim > 0 ? dim : 1);
  const std::size_t ld = dim > 0 ? static_cast<std::size_t>(dim) : 0;
  if (grad_z)
    for (std::size_t i = 0; i < static_cast<std::size_t>(t) * ld; ++i) grad_z[i] = 0.0f;
  float buf[W];
  float pos = 0.0f, neg = 0.0f;
  for (int p = 0; p < t; ++p) {
    for (int q = p + 1; q < t; ++q) {
      const float* zp = z + static_cast<std::size_t>(p) * ld;
      const float* zq = z + static_cast<std::size_t>(q) * ld;
      float s = 0.0f;
      for (std::size_t d0 = 0; d0 < ld; d0 += W) {
        const std::size_t nl = take(W, ld - d0);
        const V diff = load_n<V>(zp + d0, nl) - load_n<V>(zq + d0, nl);
        (diff * diff).storeu(buf);
        for (std::size_t k = 0; k < nl; ++k) s += buf[k];
      }
      const float m = s / static_cast<float>(dim > 0 ? dim : 1);
      float dl_dm;
      if (task_ids[p] == task_ids[q]) {
        const float root = __builtin_sqrtf(m + 1e-3f);
        pos += root;
        dl_dm = 0.5f / root / pos_den;
      } else {
        const float inv = 1.0f / (m + 0.1f);
        neg += inv;
        dl_dm = -(inv * inv) / neg_den;
      }
      if (grad_z) {
        const V c = V::set1(dl_dm * two_over_dim * scale);
        float* gp = grad_z + static_cast<std::size_t>(p) * ld;
        float* gq = grad_z + static_cast<std::size_t>(q) * ld;
        for (std::size_t d0 = 0; d0 < ld; d0 += W) {
          const std::size_t nl = take(W, ld - d0);
          const V g = c * (load_n<V>(zp + d0, nl) - load_n<V>(zq + d0, nl));
          store_n(load_n<V>(gp + d0, nl) + g, gp + d0, nl);
          store_n(load_n<V>(gq + d0, nl) - g, gq + d0, nl);
        }
      }
    }
  }
  return pos / pos_den + neg / neg_den;
}

}  // namespace loss

// The elementwise tanh over a whole array: each variant exports one (kernels/detail/parts.hpp),
// as a named noexcept function, because its gemm's tanh epilogue takes it as a template argument.
template <class V>
void tanh_map(std::size_t count, const float* x, float* y) noexcept {
  map1<V>(count, x, y, [](V v) noexcept { return tanh_v(v); });
}

// A SIMD variant's part of the table, laid out at compile time (constinit in each
// x86/*/math.cpp); Tanh is its exported tanh_map<V>.
template <class V, void (*Tanh)(std::size_t, const float*, float*) noexcept>
constexpr MathKernels math_table() noexcept {
  using Map = void (*)(std::size_t, const float*, float*);
  constexpr Map exp = [](std::size_t n, const float* x, float* y) {
    map1<V>(n, x, y, [](V v) noexcept { return exp_v(v); });
  };
  constexpr Map log = [](std::size_t n, const float* x, float* y) {
    map1<V>(n, x, y, [](V v) noexcept { return log_v(v); });
  };
  constexpr Map softplus = [](std::size_t n, const float* x, float* y) {
    map1<V>(n, x, y, [](V v) noexcept { return softplus_v(v); });
  };
  constexpr Map log_sigmoid = [](std::size_t n, const float* x, float* y) {
    map1<V>(n, x, y, [](V v) noexcept { return log_sigmoid_v(v); });
  };
  constexpr Map sigmoid = [](std::size_t n, const float* x, float* y) {
    map1<V>(n, x, y, [](V v) noexcept { return sigmoid_v(v); });
  };
  return MathKernels{
      .exp = exp,
      .log = log,
      .tanh = Tanh,
      .softplus = softplus,
      .log_sigmoid = log_sigmoid,
      .sigmoid = sigmoid,
      .tanh_gaussian_forward = loss::tanh_gaussian_forward<V>,
      .tanh_gaussian_backward = loss::tanh_gaussian_backward<V>,
      .gaussian_nll_forward = loss::gaussian_nll_forward<V>,
      .gaussian_nll_backward = loss::gaussian_nll_backward<V>,
      .club_terms = loss::club_terms<V>,
      .focal_loss = loss::focal_loss<V>,
  };
}

}  // namespace CSRO_SIMD_ABI
}  // namespace csro::kernels::simd
