#include "engine/learners/csro/mi_losses.hpp"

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

// club_gaussian without its profile counter, for variational_fit (one loss call, not two)
void gaussian_head(int rows, int latent, const float* head, float* mu, float* var) {
  for (int r = 0; r < rows; ++r) {
    const float* h = head + static_cast<std::ptrdiff_t>(r) * 2 * latent;
    std::memcpy(mu + static_cast<std::ptrdiff_t>(r) * latent, h, sizeof(float) * latent);
    K().softplus(static_cast<std::size_t>(latent), h + latent,
                 var + static_cast<std::ptrdiff_t>(r) * latent);
  }
}
}  // namespace

void club_gaussian(int rows, int latent, const float* head, float* mu, float* var) {
  const profile::Scope timed(profile::Counter::loss);
  gaussian_head(rows, latent, head, mu, var);
}

float variational_fit(int rows, int latent, const float* e, const float* head, float w_vd,
                      float* mu, float* var, float* scratch, float* grad_head) {
  const profile::Scope timed(profile::Counter::loss);
  const std::size_t count = static_cast<std::size_t>(rows) * latent;
  if (count == 0) return 0.0f;
  gaussian_head(rows, latent, head, mu, var);
  float* nll = scratch;  // count floats, reused for d/dmu below
  K().gaussian_nll_forward(count, e, mu, var, nll);
  double sum = 0.0;
  for (std::size_t i = 0; i < count; ++i) sum += nll[i];
  const float loss = static_cast<float>(w_vd * (sum / static_cast<double>(count)));

  // d(w_vd * mean nll)/d mu and /d var, then d var / d head_var = sigmoid(head_var)
  const float g = static_cast<float>(static_cast<double>(w_vd) / static_cast<double>(count));
  float* grad_mu = scratch;
  float* grad_var = scratch + count;
  K().gaussian_nll_backward(count, e, mu, var, nullptr, grad_mu, grad_var);
  for (int r = 0; r < rows; ++r) {
    const std::ptrdiff_t in = static_cast<std::ptrdiff_t>(r) * latent, out = 2 * in;
    K().sigmoid(static_cast<std::size_t>(latent), head + out + latent, grad_head + out + latent);
    for (int d = 0; d < latent; ++d) {
      grad_head[out + d] = g * grad_mu[in + d];
      grad_head[out + latent + d] *= g * grad_var[in + d];
    }
  }
  return loss;
}

ClubNegatives club_negatives_of(const std::string& name) noexcept {
  return name == "batch" ? ClubNegatives::batch : ClubNegatives::task;
}

float club_upper_bound(int tasks, int n, int latent, const float* e, const float* mu,
                       const float* var, float w_club, float* grad_e, ClubNegatives negatives) {
  const profile::Scope timed(profile::Counter::loss);
  if (tasks == 0 || n == 0) return 0.0f;
  if (negatives == ClubNegatives::batch) {
    // one block of tasks * n rows: pos = mean over every row, as the mean of the tasks' means
    // below (equal n per task); neg = mean over all (tasks * n)^2 pairs, tasks mixed; the
    // gradient of neg - pos comes back scaled by w_club
    float pos = 0, neg = 0;
    K().club_terms(tasks * n, latent, e, mu, var, w_club, &pos, &neg, grad_e);
    return static_cast<float>(w_club * (static_cast<double>(neg) - pos));
  }
  const float scale = static_cast<float>(static_cast<double>(w_club) / tasks);
  double sum = 0.0;
  const std::ptrdiff_t block = static_cast<std::ptrdiff_t>(n) * latent;
  for (int t = 0; t < tasks; ++t) {
    float pos = 0, neg = 0;
    K().club_terms(n, latent, e + t * block, mu + t * block, var + t * block, scale, &pos, &neg,
                   grad_e + t * block);
    sum += static_cast<double>(neg) - pos;
  }
  return static_cast<float>(w_club * (sum / tasks));
}

float focal_distance_metric(int tasks, int latent, const float* z, const std::int32_t* task_ids,
                            float w_z, float* grad_z) {
  const profile::Scope timed(profile::Counter::loss);
  return w_z * K().focal_loss(tasks, latent, z, task_ids, w_z, grad_z);
}

}  // namespace csro::losses
