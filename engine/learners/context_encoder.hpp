// The context encoders learners share: a transition encoder over context rows [s, a, r (, s')]
// (C -> 200 -> 200 -> 200, tanh output, spec 2) and an aggregation of a task's N rows into z.
//
//   MeanEncoder      e_j = f(c_j) in R^L, z_t = mean_j e_tj          (CSRO, FOCAL)
//   GaussianProduct  f(c_j) = (mu_j, softplus var_j) in R^2L, the posterior N(mu_t, var_t) the
//                    product of the task's N factors, z = mu_t + sqrt(var_t) eps   (PEARL, 2.2)
//
// Both train on task-major context batches of T x N rows and infer one z from up to
// D::kMaxEvalContext rows at meta-test time. Storage comes from the learner's arena.
#pragma once

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <string>

#include "engine/core/rng.hpp"
#include "engine/core/thread_pool.hpp"
#include "engine/learners/gaussian_posterior.hpp"
#include "engine/learners/learner.hpp"
#include "engine/memory/arena.hpp"
#include "engine/nn/mlp.hpp"

namespace csro::learners {

template <class D>
class MeanEncoder {
 public:
  static constexpr int L = D::L;
  using Net = nn::Mlp<kernels::Act::tanh, D::C, D::EH, D::EH, D::EH, L>;

  MeanEncoder(Arena& arena, const nn::AdamConfig& adam)
      : net_(arena, "encoder", adam),
        tape_(arena, "tape.encoder"),
        eval_tape_(arena, "tape.eval_encoder", nn::TapeMode::inference),
        z_(arena.alloc_zeroed<float>(std::size_t{D::kMaxTasks} * L, "z")),
        grad_e_(arena.alloc_zeroed<float>(std::size_t{D::kMaxCtxRows} * L, "encoder.grad_e")) {}

  Net& net() noexcept { return net_; }
  const Net& net() const noexcept { return net_; }

  // e (T*N x L, in the tape) and z (T x L) of a context batch
  const float* encode(ThreadPool& pool, const float* context, int T, int N) noexcept {
    e_ = net_.forward(pool, context, T * N, tape_);
    task_means(e_, T, N, L, z_);
    return e_;
  }
  const float* e() const noexcept { return e_; }
  const float* z() const noexcept { return z_; }

  // dL/de (T*N x L), filled by the learner's terms, then backward into the encoder's gradients
  float* grad_e() noexcept { return grad_e_; }
  void backward(ThreadPool& pool) noexcept { net_.backward(pool, tape_, grad_e_, nullptr); }

  // z = mean of e over `rows` context rows (at most D::kMaxEvalContext)
  void infer(ThreadPool& pool, const float* context, int rows, float* z) noexcept {
    const float* e = net_.forward(pool, context, rows, eval_tape_);
    task_means(e, 1, rows, L, z);
  }

 private:
  Net net_;
  typename Net::template Tape<D::kMaxCtxRows> tape_;
  typename Net::template Tape<D::kMaxEvalContext> eval_tape_;
  float *z_, *grad_e_;
  const float* e_ = nullptr;
};

template <class D>
class GaussianProduct {
 public:
  static constexpr int L = D::L;
  using Net = nn::Mlp<kernels::Act::tanh, D::C, D::EH, D::EH, D::EH, 2 * L>;  // tanh on all 2L

  GaussianProduct(Arena& arena, const nn::AdamConfig& adam)
      : net_(arena, "pearl_encoder", adam),
        tape_(arena, "tape.pearl_encoder"),
        eval_tape_(arena, "tape.eval_pearl_encoder", nn::TapeMode::inference) {
    constexpr std::size_t tl = std::size_t{D::kMaxTasks} * L;
    auto f = [&](std::size_t n, const char* what) { return arena.alloc_zeroed<float>(n, what); };
    var_rows_ = f(std::size_t{D::kMaxCtxRows} * L, "pearl.var_rows");
    grad_out_ = f(std::size_t{D::kMaxCtxRows} * 2 * L, "pearl.grad_out");
    mu_ = f(tl, "pearl.mu");
    var_ = f(tl, "pearl.var");
    grad_mu_ = f(tl, "pearl.grad_mu");
    grad_var_ = f(tl, "pearl.grad_var");
    eps_ = f(tl, "pearl.eps");
    z_ = f(tl, "z");
    eval_var_rows_ = f(std::size_t{D::kMaxEvalContext} * L, "pearl.eval_var");
  }

  Net& net() noexcept { return net_; }
  const Net& net() const noexcept { return net_; }

  // The posteriors of a context batch (T x L means and variances), and z = mu + sqrt(var) eps
  // with eps ~ N(0, I) from `noise`.
  void encode(ThreadPool& pool, const float* context, int T, int N, Rng& noise) noexcept {
    out_ = net_.forward(pool, context, T * N, tape_);
    losses::pog_posterior(T, N, L, out_, var_rows_, mu_, var_);
    for (int i = 0; i < T * L; ++i) {
      eps_[i] = noise.normal();
      z_[i] = mu_[i] + std::sqrt(var_[i]) * eps_[i];
    }
  }
  const float* z() const noexcept { return z_; }
  const float* mu() const noexcept { return mu_; }
  const float* var() const noexcept { return var_; }

  // dL/dmu_t and dL/dvar_t (T x L), set by the learner's terms
  float* grad_mu() noexcept { return grad_mu_; }
  float* grad_var() noexcept { return grad_var_; }
  // dL/dz_t added through z = mu + sqrt(var) eps
  void add_z_gradient(int i, double g) noexcept {
    grad_mu_[i] += static_cast<float>(g);
    grad_var_[i] +=
        static_cast<float>(g * eps_[i] / (2.0 * std::sqrt(static_cast<double>(var_[i]))));
  }
  // through the product of Gaussians into the encoder's gradients
  void backward(ThreadPool& pool, int T, int N) noexcept {
    losses::pog_backward(T, N, L, out_, var_rows_, mu_, var_, grad_mu_, grad_var_, grad_out_);
    net_.backward(pool, tape_, grad_out_, nullptr);
  }

  // a sample of the posterior of `rows` context rows (at most D::kMaxEvalContext)
  void infer(ThreadPool& pool, const float* context, int rows, Rng& rng, float* z) noexcept {
    const float* out = net_.forward(pool, context, rows, eval_tape_);
    float mu[L], var[L];
    losses::pog_posterior(1, rows, L, out, eval_var_rows_, mu, var);
    for (int d = 0; d < L; ++d) z[d] = mu[d] + std::sqrt(var[d]) * rng.normal();
  }

 private:
  Net net_;
  typename Net::template Tape<D::kMaxCtxRows> tape_;
  typename Net::template Tape<D::kMaxEvalContext> eval_tape_;
  float *var_rows_, *grad_out_, *mu_, *var_, *grad_mu_, *grad_var_, *eps_, *z_, *eval_var_rows_;
  const float* out_ = nullptr;
};

}  // namespace csro::learners
