// CSRO's mutual-information losses, one function each, written to read like the formulas of
// ../shared/spec/csro-algorithm.md section 3 (indices: task t, context row j, latent d).
// Each returns the loss value (summed in double, in index order, for logging) and writes the
// gradient of the *weighted* loss with respect to its differentiable input; the caller feeds that
// gradient to the net's backward. All buffers are the caller's; nothing allocates.
#pragma once

#include <cstddef>
#include <cstdint>
#include <string>

namespace csro::losses {

// L_VD = w_vd * mean_{t,j,d} [ (sg(e) - mu)^2 / (2 var) + log(var) / 2 ]        (spec 3.2)
// The CLUB net's raw (tanh) outputs are `head` (rows x 2L): mu = head[:, :L],
// var = softplus(head[:, L:]). Writes d L_VD / d head (rows x 2L) and mu, var (rows x L each);
// scratch holds 2 * rows * L floats.
float variational_fit(int rows, int latent, const float* e, const float* head, float w_vd,
                      float* mu, float* var, float* scratch, float* grad_head);

// mu = head[:, :L], var = softplus(head[:, L:]) without gradients (the frozen q_psi of L_minMI).
void club_gaussian(int rows, int latent, const float* head, float* mu, float* var);

// Where L_minMI draws its negative pairs (algo.club_negatives).
//   task:  every (i, j) inside one task of the meta-batch, as the reference does (spec 3.3);
//   batch: every (i, j) over all tasks * n rows of the meta-batch, tasks mixed.
// Within-task negatives see only how e depends on (s, a) inside one task's data: an e that
// depends on the task alone has e_j = e_i for every pair of a task, so the negative term equals
// the positive one and L_minMI is 0, however well (s, a) predict e. When the behaviour policy's
// (s, a) identify the task (each task's actions point at its goal), the encoder can read the
// task off the behaviour and the within-task bound cannot see it. With negatives from other
// tasks, q_psi(e_j | x_i) for a j of another task is poor exactly when (s, a) tell the tasks
// apart, so that shortcut is penalised; the price is that the batch bound is I(e; (s, a)) over
// the mixture of tasks, which also counts the task information L_maxMI asks e to keep.
enum class ClubNegatives : std::uint8_t { task, batch };

// "task" or "batch" (the config's spelling, checked by the schema) to the enum.
ClubNegatives club_negatives_of(const std::string& name) noexcept;

// L_minMI = w_club * ( -mean_{r,d} (e_r - mu_r)^2 / var_r + mean_{(i,j),d} (e_j - mu_i)^2 / var_i )
// over the rows r of the meta-batch and the negative pairs (i, j) of `negatives`, in closed form
// (spec 3.3): task mode, the mean over tasks of each task's n^2 pairs; batch mode, the (T n)^2
// pairs of all rows, the same algebra over T n rows (one pass of club_terms, rows in order, so
// the sums do not depend on the thread count). The positive term is the same in both modes. e,
// mu, var are (tasks * n) x L, task-major. Writes d L_minMI / d e into grad_e.
float club_upper_bound(int tasks, int n, int latent, const float* e, const float* mu,
                       const float* var, float w_club, float* grad_e,
                       ClubNegatives negatives = ClubNegatives::task);

// L_maxMI = w_z * [ POS / (n_pos + 1e-3) + NEG / (n_neg + 1e-3) ]   (FOCAL_z_loss, spec 3.4)
// over the task-level z (tasks x L) of the meta-batch; writes d L_maxMI / d z (tasks x L).
float focal_distance_metric(int tasks, int latent, const float* z, const std::int32_t* task_ids,
                            float w_z, float* grad_z);

}  // namespace csro::losses
