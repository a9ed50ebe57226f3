// The actor-critic losses (SAC backbone and BRAC), one function each, written to read like the
// formulas of ../shared/spec/csro-algorithm.md section 3 (indices: RL row k).
// Each returns the loss value (summed in double, in index order, for logging) and writes the
// gradient of the *weighted* loss with respect to its differentiable input; the caller feeds that
// gradient to the net's backward. All buffers are the caller's; nothing allocates.
#pragma once

#include <cstddef>
#include <cstdint>

namespace csro::losses {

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

}  // namespace csro::losses
