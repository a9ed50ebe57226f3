// CSRO's mutual-information losses, one function each, written to read like the formulas of
// ../shared/spec/csro-algorithm.md section 3 (indices: task t, context row j, latent d).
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

}  // namespace csro::losses
