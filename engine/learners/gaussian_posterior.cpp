#include "engine/learners/gaussian_posterior.hpp"

#include <algorithm>
#include <cmath>
#include <cstring>

#include "engine/core/profile.hpp"
#include "kernels/kernels.hpp"

namespace csro::losses {
namespace {
const kernels::KernelTable& K() {
  return kernels::active();
}
}  // namespace

void pog_posterior(int tasks, int n, int latent, const float* out, float* var_rows, float* mu_t,
                   float* var_t) {
  const profile::Scope timed(profile::Counter::loss);
  constexpr float kMinVar = 1e-7f;
  const std::ptrdiff_t width = 2 * latent;
  for (int t = 0; t < tasks; ++t) {
    for (int j = 0; j < n; ++j) {
      const std::ptrdiff_t r = static_cast<std::ptrdiff_t>(t) * n + j;
      float* v = var_rows + r * latent;
      K().softplus(static_cast<std::size_t>(latent), out + r * width + latent, v);
      for (int d = 0; d < latent; ++d) v[d] = std::max(v[d], kMinVar);
    }
    for (int d = 0; d < latent; ++d) {
      double precision = 0.0, weighted = 0.0;  // sum_j 1/var_j, sum_j mu_j/var_j, in j order
      for (int j = 0; j < n; ++j) {
        const std::ptrdiff_t r = static_cast<std::ptrdiff_t>(t) * n + j;
        const double p = 1.0 / static_cast<double>(var_rows[r * latent + d]);
        precision += p;
        weighted += static_cast<double>(out[r * width + d]) * p;
      }
      var_t[t * latent + d] = static_cast<float>(1.0 / precision);
      mu_t[t * latent + d] = static_cast<float>(weighted / precision);
    }
  }
}

void pog_backward(int tasks, int n, int latent, const float* out, const float* var_rows,
                  const float* mu_t, const float* var_t, const float* grad_mu_t,
                  const float* grad_var_t, float* grad_out) {
  const profile::Scope timed(profile::Counter::loss);
  constexpr float kMinVar = 1e-7f;
  const std::ptrdiff_t width = 2 * latent;
  for (int t = 0; t < tasks; ++t)
    for (int j = 0; j < n; ++j) {
      const std::ptrdiff_t r = static_cast<std::ptrdiff_t>(t) * n + j;
      const float* o = out + r * width;
      float* g = grad_out + r * width;
      K().sigmoid(static_cast<std::size_t>(latent), o + latent, g + latent);  // d softplus
      for (int d = 0; d < latent; ++d) {
        const double vt = var_t[t * latent + d], mt = mu_t[t * latent + d];
        const double vj = var_rows[r * latent + d], p = 1.0 / vj;
        const double gmu = grad_mu_t[t * latent + d], gvar = grad_var_t[t * latent + d];
        g[d] = static_cast<float>(gmu * vt * p);
        const double dvar_j = gvar * vt * vt * p * p - gmu * vt * (o[d] - mt) * p * p;
        g[latent + d] = vj > kMinVar ? static_cast<float>(dvar_j * g[latent + d]) : 0.0f;
      }
    }
}

float kl_to_prior(int tasks, int latent, const float* mu_t, const float* var_t, float prior_std,
                  float kl_lambda, float* grad_mu_t, float* grad_var_t) {
  const profile::Scope timed(profile::Counter::loss);
  const double sp2 = static_cast<double>(prior_std) * prior_std, w = kl_lambda;
  double sum = 0.0;
  for (int i = 0; i < tasks * latent; ++i) {
    const double v = var_t[i], m = mu_t[i];
    sum += 0.5 * std::log(sp2 / v) + (v + m * m) / (2.0 * sp2) - 0.5;
    grad_mu_t[i] = static_cast<float>(w * m / sp2);
    grad_var_t[i] = static_cast<float>(w * (-0.5 / v + 0.5 / sp2));
  }
  return static_cast<float>(w * sum);
}

}  // namespace csro::losses
