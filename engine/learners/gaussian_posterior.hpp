// The Gaussian-product task posterior of PEARL's context encoder and its KL to the prior
// (../shared/spec/baselines.md section 2.2), one function each.
// Each returns the loss value (summed in double, in index order, for logging) and writes the
// gradient of the *weighted* loss with respect to its differentiable input; the caller feeds that
// gradient to the net's backward. All buffers are the caller's; nothing allocates.
#pragma once

#include <cstddef>
#include <cstdint>

namespace csro::losses {

// The product of the n Gaussian factors of each task, per latent d: the encoder's raw outputs
// `out` ((tasks*n) x 2L, task-major) give mu_j = out[j, d] and var_j = max(softplus(out[j, L+d]),
// 1e-7); then var_t = 1 / sum_j 1/var_j and mu_t = var_t * sum_j mu_j / var_j (the prior is not a
// factor). Writes var_rows ((tasks*n) x L) and mu_t, var_t (tasks x L).
void pog_posterior(int tasks, int n, int latent, const float* out, float* var_rows, float* mu_t,
                   float* var_t);

// The gradient of pog_posterior: from dL/dmu_t and dL/dvar_t (tasks x L) to dL/dout
// ((tasks*n) x 2L). With p_j = 1/var_j: dmu_t/dmu_j = var_t p_j, dvar_t/dvar_j = var_t^2 p_j^2,
// dmu_t/dvar_j = -var_t (mu_j - mu_t) p_j^2; dvar_j/dout = sigmoid(out) where softplus > 1e-7.
void pog_backward(int tasks, int n, int latent, const float* out, const float* var_rows,
                  const float* mu_t, const float* var_t, const float* grad_mu_t,
                  const float* grad_var_t, float* grad_out);

// L_KL = kl_lambda * sum_{t,d} [ log(s_p / sigma_td) + (var_td + mu_td^2) / (2 s_p^2) - 1/2 ],
// the KL of N(mu_t, var_t) to the prior N(0, s_p^2), summed over tasks and latents (not averaged).
// Writes dL/dmu_t and dL/dvar_t (tasks x L).
float kl_to_prior(int tasks, int latent, const float* mu_t, const float* var_t, float prior_std,
                  float kl_lambda, float* grad_mu_t, float* grad_var_t);

}  // namespace csro::losses
