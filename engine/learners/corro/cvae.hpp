// CORRO's stage 1 (../shared/spec/baselines.md 4.2): a conditional VAE over single transitions,
// whose prior samples are stage 2's negatives (transitions that share (s, a) but come from
// another task's dynamics or reward).
//
//   encoder  [s, a, r, s'] -> H (ReLU) -> (m, log v) in R^2Z
//   decoder  [s, a, u]     -> H (ReLU) -> (s'^, r^),  u = m + exp(log v / 2) eps
//   L_CVAE = beta * KL(N(m, v) || N(0, I)) + mean (s'^ - s')^2 + mean (r^ - r)^2
//
// Storage comes from the learner's arena; update() and generate() allocate nothing.
#pragma once

#include <cstddef>
#include <cstring>
#include <string>

#include "engine/core/rng.hpp"
#include "engine/core/thread_pool.hpp"
#include "engine/learners/corro/corro_losses.hpp"
#include "engine/memory/arena.hpp"
#include "engine/nn/mlp.hpp"

namespace csro::learners {

// One update's L_CVAE and its three terms (the KL without beta), for the stage's log.
struct CvaeLosses {
  float loss = 0, kl = 0, mse_next_obs = 0, mse_reward = 0;
};

// MaxRows: the largest CVAE batch and the largest set of negatives generated at once.
template <int S, int A, int H, int Z, int MaxRows>
class Cvae {
 public:
  static constexpr int kIn = 2 * S + A + 1;  // [s, a, r, s']
  using Encoder = nn::Mlp<kernels::Act::identity, kIn, H, 2 * Z>;
  using Decoder = nn::Mlp<kernels::Act::identity, S + A + Z, H, S + 1>;

  Cvae(Arena& arena, const nn::AdamConfig& adam)
      : enc_(arena, "cvae.encoder", adam),
        dec_(arena, "cvae.decoder", adam),
        enc_tape_(arena, "tape.cvae.encoder"),
        dec_tape_(arena, "tape.cvae.decoder"),
        gen_tape_(arena, "tape.cvae.generate", nn::TapeMode::inference) {
    constexpr std::size_t rows = MaxRows;
    auto f = [&](std::size_t n, const char* what) { return arena.alloc_zeroed<float>(n, what); };
    eps_ = f(rows * Z, "cvae.eps");
    u_ = f(rows * Z, "cvae.u");
    dec_in_ = f(rows * (S + A + Z), "cvae.dec_in");
    next_ = f(rows * S, "cvae.next_obs");
    rew_ = f(rows, "cvae.reward");
    grad_enc_ = f(rows * 2 * Z, "cvae.grad_enc");
    grad_dec_ = f(rows * (S + 1), "cvae.grad_dec");
    grad_dec_in_ = f(rows * (S + A + Z), "cvae.grad_dec_in");
  }

  Encoder& encoder() noexcept { return enc_; }
  Decoder& decoder() noexcept { return dec_; }
  const Encoder& encoder() const noexcept { return enc_; }
  const Decoder& decoder() const noexcept { return dec_; }

  // One Adam step of both nets on L_CVAE over `rows` transitions x ([s, a, r, s'] rows); eps
  // from `noise`. Returns L_CVAE and its terms.
  CvaeLosses update(ThreadPool& pool, const float* x, int rows, float beta, Rng& noise) noexcept {
    const float* enc = enc_.forward(pool, x, rows, enc_tape_);
    for (int i = 0; i < rows * Z; ++i) eps_[i] = noise.normal();
    losses::cvae_reparameterise(rows, Z, enc, eps_, u_);
    for (int r = 0; r < rows; ++r) {
      const float* row = x + static_cast<std::ptrdiff_t>(r) * kIn;
      float* d = dec_in_ + static_cast<std::ptrdiff_t>(r) * (S + A + Z);
      std::memcpy(d, row, sizeof(float) * (S + A));
      std::memcpy(d + S + A, u_ + static_cast<std::ptrdiff_t>(r) * Z, sizeof(float) * Z);
      rew_[r] = row[S + A];
      std::memcpy(next_ + static_cast<std::ptrdiff_t>(r) * S, row + S + A + 1, sizeof(float) * S);
    }
    const float* dec = dec_.forward(pool, dec_in_, rows, dec_tape_);
    CvaeLosses out;
    float mse[2];
    out.loss = losses::cvae_kl(rows, Z, enc, beta, grad_enc_, &out.kl) +
               losses::cvae_reconstruction(rows, S, dec, next_, rew_, grad_dec_, mse);
    out.mse_next_obs = mse[0];
    out.mse_reward = mse[1];
    dec_.zero_grad();
    dec_.backward(pool, dec_tape_, grad_dec_, grad_dec_in_);
    // the decoder's input gradient in the u columns, through u = m + sigma eps
    for (int r = 0; r < rows; ++r)
      std::memcpy(u_ + static_cast<std::ptrdiff_t>(r) * Z,
                  grad_dec_in_ + static_cast<std::ptrdiff_t>(r) * (S + A + Z) + S + A,
                  sizeof(float) * Z);
    losses::cvae_reparameterise_backward(rows, Z, enc, eps_, u_, grad_enc_);
    enc_.zero_grad();
    enc_.backward(pool, enc_tape_, grad_enc_, nullptr);
    dec_.adam_step(pool);
    enc_.adam_step(pool);
    return out;
  }

  // The posterior's (m, log v) (rows x 2Z) of `rows` transitions, no gradient (a probe between
  // updates: the training tape is overwritten by the next update's forward); valid until then.
  const float* posterior(ThreadPool& pool, const float* x, int rows) noexcept {
    return enc_.forward(pool, x, rows, enc_tape_);
  }

  // (s'~, r~) = Dec([s, a, u]) with u ~ N(0, I) from the prior, no gradient: for `rows` (s, a)
  // rows (sa, rows x (S + A)); out rows x (S + 1), valid until the next call.
  const float* generate(ThreadPool& pool, const float* sa, int rows, Rng& noise) noexcept {
    for (int r = 0; r < rows; ++r) {
      float* d = dec_in_ + static_cast<std::ptrdiff_t>(r) * (S + A + Z);
      std::memcpy(d, sa + static_cast<std::ptrdiff_t>(r) * (S + A), sizeof(float) * (S + A));
      for (int k = 0; k < Z; ++k) d[S + A + k] = noise.normal();
    }
    return dec_.forward(pool, dec_in_, rows, gen_tape_);
  }

 private:
  Encoder enc_;
  Decoder dec_;
  typename Encoder::template Tape<MaxRows> enc_tape_;
  typename Decoder::template Tape<MaxRows> dec_tape_, gen_tape_;
  float *eps_, *u_, *dec_in_, *next_, *rew_, *grad_enc_, *grad_dec_, *grad_dec_in_;
};

}  // namespace csro::learners
