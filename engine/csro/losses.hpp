// The CSRO losses, one function each, written to read like the formulas of
// ../shared/spec/csro-algorithm.md section 3 (indices: task t, context row j, latent d, RL row k).
// Each returns the loss value (summed in double, in index order, for logging) and writes the
// gradient of the *weighted* loss with respect to its differentiable input; the caller feeds that
// gradient to the net's backward. All buffers are the caller's; nothing allocates.
#pragma once

#include <cstddef>
#include <cstdint>

namespace csro::losses {

// L_VD = w_vd * mean_{t,j,d} [ (sg(e) - mu)^2 / (2 var) + log(var) / 2 ]        (spec 3.2)
// The CLUB net's raw (tanh) outputs are `head` (rows x 2L): mu = head[:, :L],
// var = softplus(head[:, L:]). Writes d L_VD / d head (rows x 2L) and mu, var (rows x L each);
// scratch holds 2 * rows * L floats.
float variational_fit(int rows, int latent, const float* e, const float* head, float w_vd,
                      float* mu, float* var, float* scratch, float* grad_head);

// mu = head[:, :L], var = softplus(head[:, L:]) without gradients (the frozen q_psi of L_minMI).
void club_gaussian(int rows, int latent, const float* head, float* mu, float* var);

// L_minMI = w_club * ( -mean_{t,j,d} (e - mu)^2 / var + mean_{t,i,j,d} (e_j - mu_i)^2 / var_i )
// with the negative pairs (i, j) inside each task, in closed form (spec 3.3). e, mu, var are
// (tasks * n) x L, task-major. Writes d L_minMI / d e into grad_e.
float club_upper_bound(int tasks, int n, int latent, const float* e, const float* mu,
                       const float* var, float w_club, float* grad_e);

// L_maxMI = w_z * [ POS / (n_pos + 1e-3) + NEG / (n_neg + 1e-3) ]   (FOCAL_z_loss, spec 3.4)
// over the task-level z (tasks x L) of the meta-batch; writes d L_maxMI / d z (tasks x L).
float focal_distance_metric(int tasks, int latent, const float* z, const std::int32_t* task_ids,
                            float w_z, float* grad_z);

// y_k = reward_scale * r_k + (1 - done_k) * gamma * V_targ(s'_k, z)   (spec 3.7, no gradient)
void q_target(int rows, const float* reward, const float* done, const float* v_target_next,
              float reward_scale, float gamma, float* y);

// L_Q = mean_k (Q1_k - y_k)^2 + mean_k (Q2_k - y_k)^2   (spec 3.7). Writes dL/dQ1, dL/dQ2.
float twin_q(int rows, const float* q1, const float* q2, const float* y, float* grad_q1,
             float* grad_q2);

// L_V = mean_k (V_k - sg(min(Q1,Q2)_k - log pi_k))^2   (spec 3.8, max_entropy). Writes dL/dV.
float value(int rows, const float* v, const float* q1_new, const float* q2_new, const float* log_pi,
            bool max_entropy, float* grad_v);

// L_pi = mean_k [ log pi_k - min(Q1,Q2)_k ] + w_mean * mean(mu^2) + w_std * mean(log_std^2)
// (spec 3.9, use_brac = false). Gradients: grad_log_pi (rows), grad_q1/grad_q2 (rows: the min
// picks Q1 where Q1 <= Q2), and the regulariser gradients added into grad_mean / grad_log_std
// (rows x A).
float policy(int rows, int act_dim, const float* log_pi, const float* q1_new, const float* q2_new,
             const float* mean, const float* log_std, float w_mean, float w_std, float* grad_log_pi,
             float* grad_q1, float* grad_q2, float* grad_mean, float* grad_log_std);

// ---- BRAC, the KL divergence in dual form (spec 3.5) ------------------------------------------

// D_k = -softplus(c(s, a_b)) + log(softplus(c(s, a~)) + 1e-8) + 1, per row, from the dual critic's
// outputs on the data actions (c_data) and on the policy's actions (c_policy). Writes D (rows)
// and dD/dc_policy (rows; the policy's gradient flows through it); returns mean_k D_k.
float kl_dual_divergence(int rows, const float* c_data, const float* c_policy, float* div,
                         float* grad_c_policy);

// L_c = -mean_k D_k + gp_weight * mean_k max(slope_k - 1, 0)^2 with slope_k = sqrt(1e-8 + c_int^2)
// (spec 3.5: the reference's "gradient penalty" measures the critic's output at the interpolated
// action, not its gradient; kept as written). Writes dL_c/dc for the three row sets.
float dual_critic(int rows, const float* c_data, const float* c_policy, const float* c_interp,
                  float gp_weight, float* grad_data, float* grad_policy, float* grad_interp);

// A true gradient penalty (what BRAC's name says; algo.true_gradient_penalty):
// gp_weight * mean_k max(||g_k|| - 1, 0)^2 with g_k = dc/da at the interpolated action, the
// columns [a_col, a_col + act_dim) of the input gradient gx (rows x width), and
// ||g|| = sqrt(1e-8 + sum g^2). Writes v = dL/d gx (rows x width, zero off the action columns).
float input_gradient_penalty(int rows, int width, int a_col, int act_dim, const float* gx,
                             float gp_weight, float* v);

// ---- Offline PEARL (../shared/spec/baselines.md section 2.2) ----------------------------------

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
