// BRAC's behaviour regularisation (spec 3.5, 3.6, 3.9), the piece a learner adds to the SAC
// backbone on locomotion (algo.use_brac):
//
//   dual KL critic c(s, a, z) (the Q nets' shape): c_iter Adam steps per step on L_c, the first
//     on the step's RL batch, the others on fresh batches of the same tasks
//   divergence D(s, a~, a_b) estimated with the updated c, added to the policy loss as
//     sg(alpha) * mean D through a~
//   alpha_var moved by alpha_lr * (mean D - target_divergence), used clipped to [0, alpha_max]
//
// All storage comes from the learner's arena; nothing here allocates after construction.
#pragma once

#include <algorithm>
#include <cstddef>
#include <cstring>
#include <string>
#include <vector>

#include "engine/config/schema.hpp"
#include "engine/core/bytes.hpp"
#include "engine/core/error.hpp"
#include "engine/core/rng.hpp"
#include "engine/core/thread_pool.hpp"
#include "engine/memory/arena.hpp"
#include "engine/rl/losses.hpp"
#include "engine/rl/rl_batch.hpp"
#include "engine/rl/sac_backbone.hpp"

namespace csro::rl {

template <int S, int A, int L, int H, int MaxRows>
class Brac {
 public:
  using Sac = SacBackbone<S, A, L, H, MaxRows>;
  using Critic = typename Sac::QNet;  // c(s, a, z)
  static constexpr int W = S + A + L;
  static constexpr float kGpWeight = 5.0f;  // spec 3.5

  Brac(Arena& arena, const config::AlgoConfig& cfg)
      : cfg_(cfg),
        c_(arena, "dual_critic", Sac::adam(cfg.c_lr)),
        c_tape_(arena, "tape.dual_critic"),
        c_policy_tape_(arena, "tape.dual_critic_policy"),
        c_data_tape_(arena, "tape.dual_critic_data", nn::TapeMode::inference),
        c_gp_tape_(arena, "tape.dual_critic_gp"),
        extra_policy_tape_(arena, "tape.extra_policy", nn::TapeMode::inference),
        extra_batch_(RlBatch::allocate(arena, MaxRows, S, A, "brac.extra")),
        extra_x_(Sac::Inputs::allocate(arena, MaxRows, false, "brac.extra.x")),
        extra_pi_(Sac::PolicySample::allocate(arena, MaxRows, false, "brac.extra.pi")),
        b_(Buffers::allocate(arena)) {}

  // c from the init stream; alpha at algo.alpha_init.
  void init(Rng& init) {
    c_.init(init);
    std::fill(b_.ones, b_.ones + MaxRows, 1.0f);
    alpha_var_ = static_cast<float>(cfg_.alpha_init);
  }

  struct CriticStats {
    float loss, divergence;
  };
  // Steps 5-6: the dual critic's c_iter steps, then the divergence on the step's batch (the
  // backbone's inputs, with a~ already sampled). sample_extra(RlBatch&) draws a fresh RL batch of
  // the step's T tasks; extra_z() gives the z (T x L) its rows get.
  template <class SampleExtra, class ExtraZ>
  CriticStats train_critic(ThreadPool& pool, Sac& sac, int T, int B, SampleExtra&& sample_extra,
                           ExtraZ&& extra_z, Rng& noise) noexcept {
    const int rows = T * B;
    const auto& x = sac.inputs();
    CriticStats st{};
    st.loss = critic_step(pool, x.saz, x.sanz, rows, noise);
    for (int i = 1; i < cfg_.c_iter; ++i) {
      sample_extra(extra_batch_);
      extra_x_.build(T, B, extra_batch_, extra_z());
      sac.sample_actions(pool, extra_x_, rows, extra_policy_tape_, extra_pi_, noise);
      critic_step(pool, extra_x_.saz, extra_x_.sanz, rows, noise);
    }
    const float *cd = nullptr, *cp = nullptr;  // one net, two tapes: forwards only read the net
    pool.fork([&](ThreadPool& p) { cd = c_.forward(p, x.saz, rows, c_data_tape_); },
              [&](ThreadPool& p) { cp = c_.forward(p, x.sanz, rows, c_policy_tape_); });
    st.divergence = losses::kl_dual_divergence(rows, cd, cp, b_.div, b_.grad_div);
    return st;
  }

  // L_pi += sg(alpha) * mean_k D_k: its gradient reaches a~ through c(s, a~, z) (spec 3.9).
  // Adds to grad_a (rows x A) and returns the term's value.
  float add_to_policy_gradient(ThreadPool& pool, int rows, float divergence,
                               float* grad_a) noexcept {
    const float a = alpha();
    const float scale = a / static_cast<float>(rows);
    for (int k = 0; k < rows; ++k) b_.grad_cdiv[k] = scale * b_.grad_div[k];
    c_.backward_input(pool, c_policy_tape_, b_.grad_cdiv, b_.grad_x);
    for (int k = 0; k < rows; ++k)
      for (int i = 0; i < A; ++i)
        grad_a[k * A + i] += b_.grad_x[static_cast<std::ptrdiff_t>(k) * W + S + i];
    return a * divergence;
  }

  // step 14: dual ascent towards the target divergence (when algo.train_alpha)
  void update_alpha(float divergence) noexcept {
    if (cfg_.train_alpha)
      alpha_var_ += static_cast<float>(cfg_.alpha_lr *
                                       (static_cast<double>(divergence) - cfg_.target_divergence));
  }
  float alpha() const noexcept {
    return std::clamp(alpha_var_, 0.0f, static_cast<float>(cfg_.alpha_max));
  }

  // Checkpoint sections dual_critic.params, dual_critic.adam and alpha.
  template <class Put>
  void save_state(Put&& put) const {
    Sac::put_net(put, "dual_critic", c_);
    ByteWriter a;
    a.put<float>(alpha_var_);
    put("alpha", std::move(a).release());
  }
  template <class Get>
  void load_state(Get&& get, const std::string& source) {
    Sac::get_net(get, "dual_critic", c_, source);
    const std::span<const std::byte> a = get("alpha");
    if (a.size() != sizeof alpha_var_)
      throw Error({.file = source,
                   .key = "alpha",
                   .expected = "4 bytes",
                   .found = std::to_string(a.size()) + " bytes"});
    ByteReader r(a, source, "alpha");
    alpha_var_ = r.get<float>();
    r.finish();
  }

 private:
  struct Buffers {
    float *x_c, *grad_c, *div, *grad_div, *grad_cdiv, *grad_x, *gp_v, *gp_rho_a, *gp_rho_b, *ones;
    static Buffers allocate(Arena& arena) {
      constexpr std::size_t rows = MaxRows;
      auto f = [&](std::size_t n, const char* what) { return arena.alloc_zeroed<float>(n, what); };
      return {f(3 * rows * W, "brac.x_c"),  f(3 * rows, "brac.grad_c"),
              f(rows, "brac.div"),          f(rows, "brac.grad_div"),
              f(rows, "brac.grad_cdiv"),    f(rows * W, "brac.grad_x"),
              f(rows * W, "brac.gp_v"),     f(rows * H, "brac.gp_rho_a"),
              f(rows * H, "brac.gp_rho_b"), f(rows, "brac.ones")};
    }
  };

  // One Adam step of c on L_c (spec 3.5): rows [s, a_b, z] and [s, a~, z] given, the
  // interpolated [s, a~ + u (a_b - a~), z] with u ~ U(0, 1) built here; a~ and z detached.
  float critic_step(ThreadPool& pool, const float* x_data, const float* x_policy, int rows,
                    Rng& noise) noexcept {
    const std::ptrdiff_t block = static_cast<std::ptrdiff_t>(rows) * W;
    std::memcpy(b_.x_c, x_data, sizeof(float) * block);
    std::memcpy(b_.x_c + block, x_policy, sizeof(float) * block);
    float* interp = b_.x_c + 2 * block;
    std::memcpy(interp, x_policy, sizeof(float) * block);
    for (int k = 0; k < rows; ++k) {
      const float u = noise.uniform();
      for (int i = 0; i < A; ++i) {
        const std::ptrdiff_t col = static_cast<std::ptrdiff_t>(k) * W + S + i;
        interp[col] = x_policy[col] + u * (x_data[col] - x_policy[col]);
      }
    }
    const float* c = c_.forward(pool, b_.x_c, 3 * rows, c_tape_);
    const bool true_gp = cfg_.true_gradient_penalty;
    float loss = losses::dual_critic(rows, c, c + rows, c + 2 * rows, true_gp ? 0.0f : kGpWeight,
                                     b_.grad_c, b_.grad_c + rows, b_.grad_c + 2 * rows);
    c_.zero_grad();
    if (!true_gp) {
      c_.backward_step(pool, c_tape_, b_.grad_c, nullptr);
      return loss;
    }
    // ||dc/da|| at the interpolated actions: dc/dx from a backward with dy = 1, then the
    // penalty's weight gradient through it (MlpCore::input_gradient_backward). Its forward must
    // see the parameters before the step, so backward and Adam stay apart here.
    c_.backward(pool, c_tape_, b_.grad_c, nullptr);
    c_.forward(pool, interp, rows, c_gp_tape_);
    c_.backward_input(pool, c_gp_tape_, b_.ones, b_.grad_x);
    loss += losses::input_gradient_penalty(rows, W, S, A, b_.grad_x, kGpWeight, b_.gp_v);
    c_.core().input_gradient_backward(c_gp_tape_.core(), b_.gp_v, b_.gp_rho_a, b_.gp_rho_b);
    c_.adam_step(pool);
    return loss;
  }

  config::AlgoConfig cfg_;
  Critic c_;
  typename Critic::template Tape<3 * MaxRows> c_tape_;
  typename Critic::template Tape<MaxRows> c_policy_tape_, c_data_tape_, c_gp_tape_;
  typename Sac::Policy::template Tape<MaxRows> extra_policy_tape_;
  RlBatch extra_batch_;
  typename Sac::Inputs extra_x_;
  typename Sac::PolicySample extra_pi_;
  Buffers b_;
  float alpha_var_ = 0.0f;  // alpha before clipping
};

}  // namespace csro::rl
