// Reference transcendental and loss kernels: plain scalar loops. The transcendentals come from
// kernels/math.hpp instantiated with VecF1, so the SIMD variants (kernels/x86/*/math.cpp) can
// reproduce every output bit for bit; each loss below states its op order, which they follow.
#include "kernels/math.hpp"

#include <cmath>
#include <cstdint>

#include "kernels/detail/parts.hpp"

namespace csro::kernels::detail {
namespace {

using simd::VecF1;

float exp1(float x) {
  return simd::exp_v(VecF1{x}).v;
}
float log1(float x) {
  return simd::log_v(VecF1{x}).v;
}
float tanh1(float x) {
  return simd::tanh_v(VecF1{x}).v;
}

constexpr float kHalfLog2Pi = 0.918938533204672742f;  // log(2 pi) / 2
constexpr float kTanhLogEps = 1e-6f;                  // rlkit TanhNormal

// ---- elementwise ------------------------------------------------------------------------------
void exp_ref(std::size_t count, const float* x, float* y) {
  for (std::size_t i = 0; i < count; ++i) y[i] = exp1(x[i]);
}
void log_ref(std::size_t count, const float* x, float* y) {
  for (std::size_t i = 0; i < count; ++i) y[i] = log1(x[i]);
}
void softplus_ref(std::size_t count, const float* x, float* y) {
  for (std::size_t i = 0; i < count; ++i) y[i] = simd::softplus_v(VecF1{x[i]}).v;
}
void log_sigmoid_ref(std::size_t count, const float* x, float* y) {
  for (std::size_t i = 0; i < count; ++i) y[i] = simd::log_sigmoid_v(VecF1{x[i]}).v;
}
void sigmoid_ref(std::size_t count, const float* x, float* y) {
  for (std::size_t i = 0; i < count; ++i) y[i] = simd::sigmoid_v(VecF1{x[i]}).v;
}

// ---- tanh-Gaussian policy head ----------------------------------------------------------------
void tanh_gaussian_forward_ref(int rows, int dim, const float* mean, const float* log_std,
                               const float* eps, float* u, float* a, float* logp) {
  for (int r = 0; r < rows; ++r) {
    float acc = 0.0f;
    for (int d = 0; d < dim; ++d) {
      const std::size_t i = static_cast<std::size_t>(r) * dim + d;
      const float ls = log_std[i], e = eps[i];
      const float ui = std::fma(exp1(ls), e, mean[i]);
      const float ai = tanh1(ui);
      u[i] = ui;
      a[i] = ai;
      // log N(u; mean, std) - log(1 - a^2 + 1e-6)
      const float squash = log1(std::fma(-ai, ai, 1.0f) + kTanhLogEps);
      acc += -0.5f * e * e - ls - kHalfLog2Pi - squash;
    }
    logp[r] = acc;
  }
}

// with om = 1 - a^2:  dlogp/du = 2a om / (om + 1e-6),  da/du = om,  du/dlog_std = std * eps,
// and dlogp/dlog_std has the extra direct term -1.
void tanh_gaussian_backward_ref(int rows, int dim, const float* log_std, const float* eps,
                                const float* a, const float* grad_a, const float* grad_logp,
                                float* grad_mean, float* grad_log_std) {
  for (int r = 0; r < rows; ++r) {
    const float gl = grad_logp ? grad_logp[r] : 0.0f;
    for (int d = 0; d < dim; ++d) {
      const std::size_t i = static_cast<std::size_t>(r) * dim + d;
      const float ai = a[i];
      const float ga = grad_a ? grad_a[i] : 0.0f;
      const float om = std::fma(-ai, ai, 1.0f);
      const float dlogp_du = (ai + ai) * om / (om + kTanhLogEps);
      const float gu = std::fma(ga, om, gl * dlogp_du);
      grad_mean[i] = gu;
      grad_log_std[i] = std::fma(gu * exp1(log_std[i]), eps[i], -gl);
    }
  }
}

// ---- Gaussian NLL (variational net) -----------------------------------------------------------
void gaussian_nll_forward_ref(std::size_t count, const float* e, const float* mu, const float* var,
                              float* nll) {
  for (std::size_t i = 0; i < count; ++i) {
    const float d = e[i] - mu[i];
    nll[i] = d * d / (var[i] + var[i]) + 0.5f * log1(var[i]);
  }
}

// d/dmu = (mu - e) / var;  d/dvar = (1 - (e - mu)^2 / var) / (2 var)
void gaussian_nll_backward_ref(std::size_t count, const float* e, const float* mu, const float* var,
                               const float* grad, float* grad_mu, float* grad_var) {
  for (std::size_t i = 0; i < count; ++i) {
    const float g = grad ? grad[i] : 1.0f;
    const float d = e[i] - mu[i];
    grad_mu[i] = (mu[i] - e[i]) / var[i] * g;
    grad_var[i] = 0.5f * (1.0f - d * d / var[i]) / var[i] * g;
  }
}

// ---- CLUB terms, closed form ------------------------------------------------------------------
// Per latent dim d, with E1 = mean_j e_j, iv_i = 1/var_i and c_i = E1 - mu_i:
//   sum_i mean_j (e_j - mu_i)^2 iv_i = (mean_j (e_j - E1)^2) * sum_i iv_i + sum_i c_i^2 iv_i
//   d neg / d e_j = 2/(n^2 dim) * sum_i (e_j - mu_i) iv_i = 2/(n^2 dim) * ((e_j - E1) S1 + C1)
// with S1 = sum_i iv_i, C1 = sum_i c_i iv_i. The centred forms avoid the cancellation of
// E2 - 2 mu E1 + mu^2 when |e| is large against its spread. The per-d sums run over rows in
// order; the totals over d run in order afterwards.
void club_terms_ref(int n, int dim, const float* e, const float* mu, const float* var, float scale,
                    float* pos, float* neg, float* grad_e) {
  if (n <= 0 || dim <= 0) {
    *pos = 0.0f;
    *neg = 0.0f;
    return;
  }
  const float inv_n = 1.0f / static_cast<float>(n);
  const float k_neg = static_cast<float>(2.0 / (double(n) * n * dim));
  const float k_pos = static_cast<float>(2.0 / (double(n) * dim));
  float pos_sum = 0.0f, neg_sum = 0.0f;
  for (int d = 0; d < dim; ++d) {
    float e1 = 0.0f, s1 = 0.0f, p = 0.0f;
    for (int j = 0; j < n; ++j) {
      const std::size_t i = static_cast<std::size_t>(j) * dim + d;
      const float iv = 1.0f / var[i];
      const float diff = e[i] - mu[i];
      e1 += e[i];
      s1 += iv;
      p = std::fma(diff * diff, iv, p);
    }
    e1 *= inv_n;
    float v2 = 0.0f, c1 = 0.0f, q = 0.0f;
    for (int j = 0; j < n; ++j) {
      const std::size_t i = static_cast<std::size_t>(j) * dim + d;
      const float iv = 1.0f / var[i];
      const float dev = e[i] - e1;
      const float c = e1 - mu[i];
      v2 = std::fma(dev, dev, v2);
      c1 = std::fma(c, iv, c1);
      q = std::fma(c * c, iv, q);
    }
    pos_sum += p;
    neg_sum += std::fma(v2 * inv_n, s1, q);
    if (grad_e) {
      for (int j = 0; j < n; ++j) {
        const std::size_t i = static_cast<std::size_t>(j) * dim + d;
        const float dneg = std::fma(e[i] - e1, s1, c1);
        const float dpos = (e[i] - mu[i]) / var[i];
        grad_e[i] = (k_neg * dneg - k_pos * dpos) * scale;
      }
    }
  }
  const float nd = static_cast<float>(n) * static_cast<float>(dim);
  *pos = pos_sum / nd;
  *neg = neg_sum / nd;
}

// ---- FOCAL distance-metric loss ---------------------------------------------------------------
// Pairs in order p < q. With m = mean_d (z_p - z_q)^2, dm/dz_p = 2 (z_p - z_q) / dim, and
// dL/dm = 0.5 / sqrt(m + 1e-3) / (n_pos + 1e-3) (same task) or -1 / (m + 0.1)^2 / (n_neg + 1e-3).
float focal_loss_ref(int t, int dim, const float* z, const std::int32_t* task_ids, float scale,
                     float* grad_z) {
  int n_pos = 0, n_neg = 0;
  for (int p = 0; p < t; ++p)
    for (int q = p + 1; q < t; ++q) (task_ids[p] == task_ids[q] ? n_pos : n_neg) += 1;
  const float pos_den = static_cast<float>(n_pos) + 1e-3f;
  const float neg_den = static_cast<float>(n_neg) + 1e-3f;
  const float two_over_dim = 2.0f / static_cast<float>(dim > 0 ? dim : 1);
  if (grad_z)
    for (std::size_t i = 0; i < static_cast<std::size_t>(t) * (dim > 0 ? dim : 0); ++i)
      grad_z[i] = 0.0f;
  float pos = 0.0f, neg = 0.0f;
  for (int p = 0; p < t; ++p) {
    for (int q = p + 1; q < t; ++q) {
      const float* zp = z + static_cast<std::size_t>(p) * dim;
      const float* zq = z + static_cast<std::size_t>(q) * dim;
      float s = 0.0f;
      for (int d = 0; d < dim; ++d) {
        const float diff = zp[d] - zq[d];
        s += diff * diff;
      }
      const float m = s / static_cast<float>(dim > 0 ? dim : 1);
      float dl_dm;
      if (task_ids[p] == task_ids[q]) {
        const float root = std::sqrt(m + 1e-3f);
        pos += root;
        dl_dm = 0.5f / root / pos_den;
      } else {
        const float inv = 1.0f / (m + 0.1f);
        neg += inv;
        dl_dm = -(inv * inv) / neg_den;
      }
      if (grad_z) {
        const float c = dl_dm * two_over_dim * scale;
        float* gp = grad_z + static_cast<std::size_t>(p) * dim;
        float* gq = grad_z + static_cast<std::size_t>(q) * dim;
        for (int d = 0; d < dim; ++d) {
          const float g = c * (zp[d] - zq[d]);
          gp[d] += g;
          gq[d] -= g;
        }
      }
    }
  }
  return pos / pos_den + neg / neg_den;
}

}  // namespace

void tanh_ref(std::size_t count, const float* x, float* y) noexcept {
  for (std::size_t i = 0; i < count; ++i) y[i] = tanh1(x[i]);
}

constinit const MathKernels math_ref{
    .exp = exp_ref,
    .log = log_ref,
    .tanh = tanh_ref,
    .softplus = softplus_ref,
    .log_sigmoid = log_sigmoid_ref,
    .sigmoid = sigmoid_ref,
    .tanh_gaussian_forward = tanh_gaussian_forward_ref,
    .tanh_gaussian_backward = tanh_gaussian_backward_ref,
    .gaussian_nll_forward = gaussian_nll_forward_ref,
    .gaussian_nll_backward = gaussian_nll_backward_ref,
    .club_terms = club_terms_ref,
    .focal_loss = focal_loss_ref,
};

}  // namespace csro::kernels::detail
