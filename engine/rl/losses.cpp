#include "engine/rl/losses.hpp"

#include <algorithm>
#include <cmath>
#include <cstring>

#include "engine/core/profile.hpp"

namespace csro::losses {
void q_target(int rows, const float* reward, const float* done, const float* v_target_next,
              float reward_scale, float gamma, float* y) {
  const profile::Scope timed(profile::Counter::loss);
  for (int k = 0; k < rows; ++k)
    y[k] = reward_scale * reward[k] + (1.0f - done[k]) * gamma * v_target_next[k];
}

float twin_q(int rows, const float* q1, const float* q2, const float* y, float* grad_q1,
             float* grad_q2) {
  const profile::Scope timed(profile::Counter::loss);
  if (rows == 0) return 0.0f;
  const float g = static_cast<float>(2.0 / rows);
  double s1 = 0, s2 = 0;
  for (int k = 0; k < rows; ++k) {
    const float d1 = q1[k] - y[k], d2 = q2[k] - y[k];
    s1 += static_cast<double>(d1) * d1;
    s2 += static_cast<double>(d2) * d2;
    grad_q1[k] = g * d1;
    grad_q2[k] = g * d2;
  }
  return static_cast<float>(s1 / rows + s2 / rows);
}

float value(int rows, const float* v, const float* q1_new, const float* q2_new, const float* log_pi,
            bool max_entropy, float* grad_v) {
  const profile::Scope timed(profile::Counter::loss);
  if (rows == 0) return 0.0f;
  const float g = static_cast<float>(2.0 / rows);
  double s = 0;
  for (int k = 0; k < rows; ++k) {
    const float min_q = q1_new[k] <= q2_new[k] ? q1_new[k] : q2_new[k];
    const float v_hat = max_entropy ? min_q - log_pi[k] : min_q;
    const float d = v[k] - v_hat;
    s += static_cast<double>(d) * d;
    grad_v[k] = g * d;
  }
  return static_cast<float>(s / rows);
}

float policy(int rows, int act_dim, const float* log_pi, const float* q1_new, const float* q2_new,
             const float* mean, const float* log_std, float w_mean, float w_std, float* grad_log_pi,
             float* grad_q1, float* grad_q2, float* grad_mean, float* grad_log_std) {
  const profile::Scope timed(profile::Counter::loss);
  if (rows == 0) return 0.0f;
  const float inv_rows = static_cast<float>(1.0 / rows);
  double s = 0;
  for (int k = 0; k < rows; ++k) {
    const bool first = q1_new[k] <= q2_new[k];
    s += static_cast<double>(log_pi[k]) - (first ? q1_new[k] : q2_new[k]);
    grad_log_pi[k] = inv_rows;
    grad_q1[k] = first ? -inv_rows : 0.0f;
    grad_q2[k] = first ? 0.0f : -inv_rows;
  }
  const std::size_t count = static_cast<std::size_t>(rows) * act_dim;
  const float gm = static_cast<float>(2.0 * w_mean / static_cast<double>(count));
  const float gs = static_cast<float>(2.0 * w_std / static_cast<double>(count));
  double sm = 0, ss = 0;
  for (std::size_t i = 0; i < count; ++i) {
    sm += static_cast<double>(mean[i]) * mean[i];
    ss += static_cast<double>(log_std[i]) * log_std[i];
    grad_mean[i] += gm * mean[i];
    grad_log_std[i] += gs * log_std[i];
  }
  const double reg =
      w_mean * (sm / static_cast<double>(count)) + w_std * (ss / static_cast<double>(count));
  return static_cast<float>(s / rows + reg);
}

float input_gradient_penalty(int rows, int width, int a_col, int act_dim, const float* gx,
                             float gp_weight, float* v) {
  const profile::Scope timed(profile::Counter::loss);
  if (rows == 0) return 0.0f;
  const double inv = 1.0 / rows;
  double sum = 0.0;
  for (int k = 0; k < rows; ++k) {
    const float* g = gx + static_cast<std::ptrdiff_t>(k) * width + a_col;
    float* out = v + static_cast<std::ptrdiff_t>(k) * width;
    std::fill(out, out + width, 0.0f);
    double sq = 1e-8;
    for (int i = 0; i < act_dim; ++i) sq += static_cast<double>(g[i]) * g[i];
    const double norm = std::sqrt(sq), excess = std::max(norm - 1.0, 0.0);
    sum += excess * excess;
    for (int i = 0; i < act_dim; ++i)
      out[a_col + i] = static_cast<float>(gp_weight * 2.0 * excess * (g[i] / norm) * inv);
  }
  return static_cast<float>(gp_weight * sum * inv);
}

namespace {
// the reference's soft_relu: log(1 + e^-|x|) + max(x, 0), and its derivative sigmoid(x)
double soft_relu(double x) {
  return std::log1p(std::exp(-std::abs(x))) + std::max(x, 0.0);
}
double sigmoid(double x) {
  return 1.0 / (1.0 + std::exp(-x));
}
}  // namespace

float kl_dual_divergence(int rows, const float* c_data, const float* c_policy, float* div,
                         float* grad_c_policy) {
  const profile::Scope timed(profile::Counter::loss);
  double sum = 0.0;
  for (int k = 0; k < rows; ++k) {
    const double sp = soft_relu(c_policy[k]);
    const double d = -soft_relu(c_data[k]) + std::log(sp + 1e-8) + 1.0;
    div[k] = static_cast<float>(d);
    grad_c_policy[k] = static_cast<float>(sigmoid(c_policy[k]) / (sp + 1e-8));
    sum += d;
  }
  return rows > 0 ? static_cast<float>(sum / rows) : 0.0f;
}

float dual_critic(int rows, const float* c_data, const float* c_policy, const float* c_interp,
                  float gp_weight, float* grad_data, float* grad_policy, float* grad_interp) {
  const profile::Scope timed(profile::Counter::loss);
  if (rows == 0) return 0.0f;
  const double inv = 1.0 / rows;
  double div = 0.0, gp = 0.0;
  for (int k = 0; k < rows; ++k) {
    const double sp = soft_relu(c_policy[k]);
    div += -soft_relu(c_data[k]) + std::log(sp + 1e-8) + 1.0;
    grad_data[k] = static_cast<float>(sigmoid(c_data[k]) * inv);  // d(-D)/dc_data
    grad_policy[k] = static_cast<float>(-sigmoid(c_policy[k]) / (sp + 1e-8) * inv);
    const double c = c_interp[k], slope = std::sqrt(1e-8 + c * c),
                 excess = std::max(slope - 1.0, 0.0);
    gp += excess * excess;
    grad_interp[k] = static_cast<float>(gp_weight * 2.0 * excess * (c / slope) * inv);
  }
  return static_cast<float>(-div * inv + gp_weight * gp * inv);
}

}  // namespace csro::losses
