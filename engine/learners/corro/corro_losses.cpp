#include "engine/learners/corro/corro_losses.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstddef>

#include "engine/core/fatal.hpp"
#include "engine/core/profile.hpp"

namespace csro::losses {

namespace {
constexpr double kNormEps = 1e-12;  // F.normalize's eps
// stack bounds, so the per-step losses allocate nothing (CORRO uses 16 negatives, L <= 40)
constexpr int kMaxNegatives = 255, kMaxLatent = 256;

double dot(const float* a, const float* b, int n) {
  double s = 0.0;
  for (int i = 0; i < n; ++i) s += static_cast<double>(a[i]) * b[i];
  return s;
}
}  // namespace

void cvae_reparameterise(int rows, int z_dim, const float* enc, const float* eps, float* u) {
  const profile::Scope timed(profile::Counter::loss);
  for (int r = 0; r < rows; ++r) {
    const float* m = enc + static_cast<std::ptrdiff_t>(r) * 2 * z_dim;
    const float* log_v = m + z_dim;
    for (int k = 0; k < z_dim; ++k) {
      const std::ptrdiff_t i = static_cast<std::ptrdiff_t>(r) * z_dim + k;
      u[i] = static_cast<float>(m[k] + std::exp(0.5 * log_v[k]) * eps[i]);
    }
  }
}

void cvae_reparameterise_backward(int rows, int z_dim, const float* enc, const float* eps,
                                  const float* grad_u, float* grad_enc) {
  const profile::Scope timed(profile::Counter::loss);
  for (int r = 0; r < rows; ++r) {
    const float* log_v = enc + static_cast<std::ptrdiff_t>(r) * 2 * z_dim + z_dim;
    float* g_m = grad_enc + static_cast<std::ptrdiff_t>(r) * 2 * z_dim;
    float* g_log_v = g_m + z_dim;
    for (int k = 0; k < z_dim; ++k) {
      const std::ptrdiff_t i = static_cast<std::ptrdiff_t>(r) * z_dim + k;
      g_m[k] += grad_u[i];
      g_log_v[k] += static_cast<float>(grad_u[i] * 0.5 * std::exp(0.5 * log_v[k]) * eps[i]);
    }
  }
}

float cvae_kl(int rows, int z_dim, const float* enc, float beta, float* grad_enc, float* kl) {
  const profile::Scope timed(profile::Counter::loss);
  const double scale = static_cast<double>(beta) / rows;
  double sum = 0.0;
  for (int r = 0; r < rows; ++r) {
    const float* m = enc + static_cast<std::ptrdiff_t>(r) * 2 * z_dim;
    const float* log_v = m + z_dim;
    float* g_m = grad_enc + static_cast<std::ptrdiff_t>(r) * 2 * z_dim;
    float* g_log_v = g_m + z_dim;
    for (int k = 0; k < z_dim; ++k) {
      const double mk = m[k], lv = log_v[k], v = std::exp(lv);
      sum += -0.5 * (1.0 + lv - mk * mk - v);
      g_m[k] = static_cast<float>(scale * mk);
      g_log_v[k] = static_cast<float>(scale * -0.5 * (1.0 - v));
    }
  }
  if (kl) *kl = static_cast<float>(sum / rows);
  return static_cast<float>(scale * sum);
}

float cvae_reconstruction(int rows, int obs_dim, const float* dec, const float* next_obs,
                          const float* reward, float* grad_dec, float* mse) {
  const profile::Scope timed(profile::Counter::loss);
  const int w = obs_dim + 1;
  const double n_obs = static_cast<double>(rows) * obs_dim;
  double obs_sum = 0.0, rew_sum = 0.0;
  for (int r = 0; r < rows; ++r) {
    const float* d = dec + static_cast<std::ptrdiff_t>(r) * w;
    float* g = grad_dec + static_cast<std::ptrdiff_t>(r) * w;
    for (int i = 0; i < obs_dim; ++i) {
      const double e =
          static_cast<double>(d[i]) - next_obs[static_cast<std::ptrdiff_t>(r) * obs_dim + i];
      obs_sum += e * e;
      g[i] = static_cast<float>(2.0 * e / n_obs);
    }
    const double e = static_cast<double>(d[obs_dim]) - reward[r];
    rew_sum += e * e;
    g[obs_dim] = static_cast<float>(2.0 * e / rows);
  }
  if (mse) {
    mse[0] = static_cast<float>(obs_sum / n_obs);
    mse[1] = static_cast<float>(rew_sum / rows);
  }
  return static_cast<float>(obs_sum / n_obs + rew_sum / rows);
}

void l2_normalize(int rows, int width, const float* x, float* y, float* norms) {
  const profile::Scope timed(profile::Counter::loss);
  for (int r = 0; r < rows; ++r) {
    const float* xr = x + static_cast<std::ptrdiff_t>(r) * width;
    const double n = std::max(std::sqrt(dot(xr, xr, width)), kNormEps);
    norms[r] = static_cast<float>(n);
    for (int i = 0; i < width; ++i)
      y[static_cast<std::ptrdiff_t>(r) * width + i] = static_cast<float>(xr[i] / n);
  }
}

void l2_normalize_backward(int rows, int width, const float* y, const float* norms,
                           const float* grad_y, float* grad_x) {
  const profile::Scope timed(profile::Counter::loss);
  for (int r = 0; r < rows; ++r) {
    const std::ptrdiff_t o = static_cast<std::ptrdiff_t>(r) * width;
    float* gx = grad_x + o;
    if (norms[r] <= kNormEps) {
      std::fill(gx, gx + width, 0.0f);
      continue;
    }
    const double yg = dot(y + o, grad_y + o, width);
    for (int i = 0; i < width; ++i)
      gx[i] = static_cast<float>((grad_y[o + i] - y[o + i] * yg) / norms[r]);
  }
}

float info_nce(int b, int m_neg, int latent, const float* q, const float* k, const float* n,
               float tau, float* grad_q, float* grad_k, float* grad_n) {
  const profile::Scope timed(profile::Counter::loss);
  CSRO_ASSERT(m_neg <= kMaxNegatives);
  const double inv_tau = 1.0 / tau, inv_b = 1.0 / b;
  std::array<double, kMaxNegatives + 1> logit{};
  double loss = 0.0;
  for (int i = 0; i < b; ++i) {
    const float* qi = q + static_cast<std::ptrdiff_t>(i) * latent;
    const float* ki = k + static_cast<std::ptrdiff_t>(i) * latent;
    const float* ni = n + static_cast<std::ptrdiff_t>(i) * m_neg * latent;
    logit[0] = dot(qi, ki, latent) * inv_tau;  // the positive at index 0
    for (int m = 0; m < m_neg; ++m) logit[m + 1] = dot(qi, ni + m * latent, latent) * inv_tau;
    const double top = *std::max_element(logit.begin(), logit.begin() + m_neg + 1);
    double z = 0.0;
    for (int m = 0; m <= m_neg; ++m) z += std::exp(logit[m] - top);
    loss += top + std::log(z) - logit[0];
    // d loss_i / d logit_j = softmax_j - [j = 0], then through logit = q.x / tau
    float* gq = grad_q + static_cast<std::ptrdiff_t>(i) * latent;
    float* gk = grad_k + static_cast<std::ptrdiff_t>(i) * latent;
    float* gn = grad_n + static_cast<std::ptrdiff_t>(i) * m_neg * latent;
    const double d0 = (std::exp(logit[0] - top) / z - 1.0) * inv_b * inv_tau;
    for (int d = 0; d < latent; ++d) {
      gq[d] = static_cast<float>(d0 * ki[d]);
      gk[d] = static_cast<float>(d0 * qi[d]);
    }
    for (int m = 0; m < m_neg; ++m) {
      const double dm = std::exp(logit[m + 1] - top) / z * inv_b * inv_tau;
      for (int d = 0; d < latent; ++d) {
        gq[d] = static_cast<float>(gq[d] + dm * ni[m * latent + d]);
        gn[m * latent + d] = static_cast<float>(dm * qi[d]);
      }
    }
  }
  return static_cast<float>(loss * inv_b);
}

void attention_aggregate(int tasks, int n, int latent, const float* e, const float* w, float bias,
                         float* weights, float* z) {
  const profile::Scope timed(profile::Counter::loss);
  for (int t = 0; t < tasks; ++t) {
    const float* et = e + static_cast<std::ptrdiff_t>(t) * n * latent;
    float* a = weights + static_cast<std::ptrdiff_t>(t) * n;
    double top = -INFINITY;
    for (int j = 0; j < n; ++j) {
      const double s = dot(w, et + static_cast<std::ptrdiff_t>(j) * latent, latent) + bias;
      a[j] = static_cast<float>(s);
      top = std::max(top, s);
    }
    double sum = 0.0;
    for (int j = 0; j < n; ++j) sum += std::exp(a[j] - top);
    for (int j = 0; j < n; ++j) a[j] = static_cast<float>(std::exp(a[j] - top) / sum);
    for (int d = 0; d < latent; ++d) {
      double zd = 0.0;
      for (int j = 0; j < n; ++j)
        zd += static_cast<double>(a[j]) * et[static_cast<std::ptrdiff_t>(j) * latent + d];
      z[t * latent + d] = static_cast<float>(zd);
    }
  }
}

float attention_aggregate_backward(int tasks, int n, int latent, const float* e,
                                   const float* weights, const float* grad_z, float* grad_w) {
  const profile::Scope timed(profile::Counter::loss);
  CSRO_ASSERT(latent <= kMaxLatent);
  std::array<double, kMaxLatent> gw{};
  double g_bias = 0.0;
  for (int t = 0; t < tasks; ++t) {
    const float* et = e + static_cast<std::ptrdiff_t>(t) * n * latent;
    const float* a = weights + static_cast<std::ptrdiff_t>(t) * n;
    const float* gz = grad_z + t * latent;
    // g_j = dL/da_j = gz . e_j; through the softmax: ds_j = a_j (g_j - sum_k a_k g_k)
    double mean_g = 0.0;
    for (int j = 0; j < n; ++j)
      mean_g += a[j] * dot(gz, et + static_cast<std::ptrdiff_t>(j) * latent, latent);
    for (int j = 0; j < n; ++j) {
      const float* ej = et + static_cast<std::ptrdiff_t>(j) * latent;
      const double ds = a[j] * (dot(gz, ej, latent) - mean_g);
      for (int d = 0; d < latent; ++d) gw[static_cast<std::size_t>(d)] += ds * ej[d];
      g_bias += ds;
    }
  }
  for (int d = 0; d < latent; ++d) grad_w[d] = static_cast<float>(gw[static_cast<std::size_t>(d)]);
  return static_cast<float>(g_bias);
}

}  // namespace csro::losses
