// CORRO's losses (../shared/spec/baselines.md section 4), one function each, written to read like
// the spec's formulas. Each returns the loss value (summed in double, in index order) and writes
// the gradient with respect to its differentiable inputs; all buffers are the caller's and
// nothing allocates. Rows are row-major; b is a batch, L a latent width.
#pragma once

namespace csro::losses {

// ---- stage 1: the CVAE (4.2) ----------------------------------------------------------------

// u = m + exp(log v / 2) eps, from the CVAE encoder's outputs enc ((rows x 2Z): m, then log v)
void cvae_reparameterise(int rows, int z_dim, const float* enc, const float* eps, float* u);
// adds dL/du through u = m + exp(log v / 2) eps into grad_enc (rows x 2Z)
void cvae_reparameterise_backward(int rows, int z_dim, const float* enc, const float* eps,
                                  const float* grad_u, float* grad_enc);

// beta * mean_rows[ -1/2 sum_k (1 + log v_k - m_k^2 - v_k) ]: the KL of N(m, v) to N(0, I),
// averaged over rows. Writes (not adds) its gradient into grad_enc (rows x 2Z), and the KL
// without beta into *kl when given (for the stage's log).
float cvae_kl(int rows, int z_dim, const float* enc, float beta, float* grad_enc,
              float* kl = nullptr);

// mean((s'^ - s')^2) + mean((r^ - r)^2), each averaged over its elements: dec ((rows x (S+1)):
// s'^, then r^) against next_obs (rows x S) and reward (rows). Writes grad_dec (rows x (S+1)),
// and the two MSEs into mse[0] (s') and mse[1] (r) when given (for the stage's log).
float cvae_reconstruction(int rows, int obs_dim, const float* dec, const float* next_obs,
                          const float* reward, float* grad_dec, float* mse = nullptr);

// ---- stage 2: the InfoNCE transition encoder (4.3) ---------------------------------------------

// y = x / max(||x||, 1e-12) per row (F.normalize); norms (rows) keeps max(||x||, 1e-12).
void l2_normalize(int rows, int width, const float* x, float* y, float* norms);
// dL/dx = (dL/dy - y (y . dL/dy)) / ||x|| per row (0 where ||x|| <= 1e-12, as F.normalize's
// clamp has no gradient there).
void l2_normalize_backward(int rows, int width, const float* y, const float* norms,
                           const float* grad_y, float* grad_x);

// L_NCE = mean_i -log( exp(q_i.k_i / tau) / (exp(q_i.k_i / tau) + sum_m exp(q_i.n_im / tau)) )
// with b queries q and keys k (b x L) and m_neg negatives per query n ((b * m_neg) x L,
// query-major). Writes grad_q, grad_k (b x L) and grad_n ((b * m_neg) x L).
float info_nce(int b, int m_neg, int latent, const float* q, const float* k, const float* n,
               float tau, float* grad_q, float* grad_k, float* grad_n);

// ---- stage 3: the self-attention aggregator (4.1) ----------------------------------------------

// Per task t of n rows e_tj (tasks*n x L): score_j = w . e_tj + bias, a_t = softmax_j(score),
// z_t = sum_j a_tj e_tj (tasks x L). weights (tasks*n) keeps a for the backward.
void attention_aggregate(int tasks, int n, int latent, const float* e, const float* w, float bias,
                         float* weights, float* z);
// From dL/dz (tasks x L) to dL/dw (L, written) and dL/dbias (returned); e is frozen (CORRO's
// stage 3 trains only the aggregator, through the Q loss).
float attention_aggregate_backward(int tasks, int n, int latent, const float* e,
                                   const float* weights, const float* grad_z, float* grad_w);

}  // namespace csro::losses
