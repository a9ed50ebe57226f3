// The CSRO meta-trainer: one gradient step in the order of ../shared/spec/csro-algorithm.md
// section 4, over compile-time sizes.
//
//   context batch (T x N rows) -> encoder e -> z_t = mean_j e_tj
//   CLUB net q_psi: L_VD step (on sg(e))       -> then frozen for L_minMI
//   encoder: L_maxMI(z) + L_minMI(e)            (FOCAL = the same with use_club = false)
//   RL batch (T x B rows): twin Q, V with a Polyak target, tanh-Gaussian policy; z detached
//
// What the reference computes twice with the same result is computed once here: it runs the
// encoder five times per step, but the encoder's parameters only change at the Adam step in 10,
// so steps 3 and 9 see the same e (and the extra dual-critic batches of step 5 reuse z). What is
// switched off is not computed at all: with use_brac = false (the point robot) there is no dual
// critic, no divergence and no alpha update (alpha has no effect there; the reference still
// trains them, spec 9.2). With use_brac = true (locomotion): the dual KL critic c takes c_iter
// Adam steps per step (the first on this RL batch, the others on fresh batches of the same
// tasks), the policy loss gains sg(alpha) * D(s, a~, a_b) through a~ (spec 3.5, 3.9), and
// alpha_var moves by alpha_lr * (mean D - target_divergence), used clipped to [0, alpha_max] (3.6).
//
// Offline PEARL (algo.name = "offpearl", ../shared/spec/baselines.md 2.2) is this trainer with
// PEARL's probabilistic encoder in place of the CSRO one: 2L outputs per context row, a product of
// Gaussians per task, z sampled from it; the encoder learns from kl_lambda * KL(posterior ||
// N(0, s_p^2)) and from the Q loss (Q1 and Q2 see z with its gradient; V, the policy and the
// target V see it detached). No CLUB and no FOCAL term. Its Z Loss column logs L_KL.
//
// Memory: every buffer and tape comes from one arena sized at construction for the compile-time
// maxima (Dims). step() makes no heap allocation.
#pragma once

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <span>
#include <string>
#include <vector>

#include "engine/config/schema.hpp"
#include "engine/core/error.hpp"
#include "engine/core/rng.hpp"
#include "engine/core/thread_pool.hpp"
#include "engine/csro/losses.hpp"
#include "engine/data/dataset.hpp"
#include "engine/memory/arena.hpp"
#include "engine/nn/mlp.hpp"
#include "kernels/kernels.hpp"

namespace csro::meta {

using kernels::Act;

// Compile-time sizes of one learner instantiation. Hidden widths are the paper's (spec 2):
// 256 for policy/Q/V, 200 for the encoder and the CLUB net.
template <int ObsDim, int ActDim, int Latent, bool NextObsInContext, int MaxTasks, int MaxContext,
          int MaxBatch, int Hidden = 256, int EncoderHidden = 200>
struct Dims {
  static constexpr int S = ObsDim, A = ActDim, L = Latent;
  static constexpr bool kNextObs = NextObsInContext;
  static constexpr int C = S + A + 1 + (NextObsInContext ? S : 0);  // [s, a, r (, s')]
  static constexpr int kClubIn = S + A;                             // (s, a)
  static constexpr int kMaxTasks = MaxTasks, kMaxContext = MaxContext, kMaxBatch = MaxBatch;
  static constexpr int kMaxCtxRows = MaxTasks * MaxContext;
  static constexpr int kMaxRlRows = MaxTasks * MaxBatch;
  static constexpr int H = Hidden, EH = EncoderHidden;
  // the largest context the meta-test protocols infer z from
  static constexpr int kMaxEvalContext = 2048;
};

// Train-time statistics of one step (the reference's loss columns).
struct StepStats {
  float qf_loss = 0, vf_loss = 0, policy_loss = 0;
  float vd_loss = 0, club_loss = 0, z_loss = 0;
  float q_mean = 0, v_mean = 0, log_pi_mean = 0, policy_mean = 0, policy_log_std = 0;
  float z_mean_abs = 0;
  float dual_critic_loss = 0, divergence = 0, alpha = 0;  // BRAC (0 with use_brac = false)
};

template <class D>
class Trainer {
 public:
  static constexpr int S = D::S, A = D::A, L = D::L, C = D::C;
  static constexpr float kLogStdMin = -20.0f, kLogStdMax = 0.0f;  // spec 2 (CSRO clamps at 0)

  using Encoder = nn::Mlp<Act::tanh, C, D::EH, D::EH, D::EH, L>;
  using PearlEncoder = nn::Mlp<Act::tanh, C, D::EH, D::EH, D::EH, 2 * L>;  // tanh on all 2L (2.2)
  using ClubNet = nn::Mlp<Act::tanh, D::kClubIn, D::EH, D::EH, D::EH, 2 * L>;
  using Policy = nn::Mlp<Act::identity, S + L, D::H, D::H, D::H, 2 * A>;
  using QNet = nn::Mlp<Act::identity, S + A + L, D::H, D::H, D::H, 1>;
  using VNet = nn::Mlp<Act::identity, S + L, D::H, D::H, D::H, 1>;

  // Validates that the config's run-time sizes fit this instantiation; throws csro::Error
  // naming the key otherwise.
  static void check_config(const config::Config& cfg, const std::string& file) {
    auto fail = [&](const char* key, const std::string& expected, long long found) {
      throw Error({.file = file, .key = key, .expected = expected, .found = std::to_string(found)});
    };
    const auto& a = cfg.algo;
    if (a.latent_size != L)
      fail("algo.latent_size", std::to_string(L) + " (compiled)", a.latent_size);
    if (a.net_size != D::H) fail("algo.net_size", std::to_string(D::H) + " (compiled)", a.net_size);
    if (a.encoder_size != D::EH)
      fail("algo.encoder_size", std::to_string(D::EH) + " (compiled)", a.encoder_size);
    if (a.use_next_obs_in_context != D::kNextObs)
      fail("algo.use_next_obs_in_context", D::kNextObs ? "true (compiled)" : "false (compiled)",
           a.use_next_obs_in_context);
    if (a.meta_batch > D::kMaxTasks)
      fail("algo.meta_batch", "at most " + std::to_string(D::kMaxTasks), a.meta_batch);
    if (a.embedding_batch_size > D::kMaxContext)
      fail("algo.embedding_batch_size", "at most " + std::to_string(D::kMaxContext),
           a.embedding_batch_size);
    if (a.batch_size > D::kMaxBatch)
      fail("algo.batch_size", "at most " + std::to_string(D::kMaxBatch), a.batch_size);
    if (a.use_value_penalty)
      fail("algo.use_value_penalty", "false (the reference keeps it off; not implemented)", 1);
    if (cfg.env.n_train_tasks > 1024)
      fail("env.n_train_tasks", "at most 1024", cfg.env.n_train_tasks);
    if (a.meta_batch > cfg.env.n_train_tasks)
      fail("algo.meta_batch", "at most env.n_train_tasks", a.meta_batch);
  }

  static constexpr std::size_t arena_bytes() {
    constexpr std::size_t ctx = D::kMaxCtxRows, rl = D::kMaxRlRows;
    using nn::TapeMode;
    std::size_t b = Encoder::kArenaBytes + PearlEncoder::kArenaBytes + ClubNet::kArenaBytes +
                    Policy::kArenaBytes + 2 * QNet::kArenaBytes + 2 * VNet::kArenaBytes;
    b += Encoder::template Tape<D::kMaxCtxRows>::arena_bytes(TapeMode::train);
    b += PearlEncoder::template Tape<D::kMaxCtxRows>::arena_bytes(TapeMode::train);
    b += PearlEncoder::template Tape<D::kMaxEvalContext>::arena_bytes(TapeMode::inference);
    b += ClubNet::template Tape<D::kMaxCtxRows>::arena_bytes(TapeMode::train);
    b += Policy::template Tape<D::kMaxRlRows>::arena_bytes(TapeMode::train);
    b += 4 * QNet::template Tape<D::kMaxRlRows>::arena_bytes(TapeMode::train);
    b += VNet::template Tape<D::kMaxRlRows>::arena_bytes(TapeMode::train);
    b += VNet::template Tape<D::kMaxRlRows>::arena_bytes(TapeMode::inference);
    b += QNet::kArenaBytes;  // the dual critic c
    b += QNet::template Tape<3 * D::kMaxRlRows>::arena_bytes(TapeMode::train);
    b += 2 * QNet::template Tape<D::kMaxRlRows>::arena_bytes(TapeMode::train);
    b += QNet::template Tape<D::kMaxRlRows>::arena_bytes(TapeMode::inference);
    b += Policy::template Tape<D::kMaxRlRows>::arena_bytes(TapeMode::inference);
    b += Encoder::template Tape<D::kMaxEvalContext>::arena_bytes(TapeMode::inference);
    b += Policy::template Tape<1>::arena_bytes(TapeMode::inference);
    // plain buffers (see allocate_buffers), plus 64-byte rounding slack for each of them
    constexpr std::size_t sample = std::max(D::kMaxContext, D::kMaxBatch);
    const std::size_t floats = ctx * (C + D::kClubIn + 7 * L) + D::kMaxTasks * 7 * L +
                               D::kMaxEvalContext * L +
                               rl * (2 * S + A + 2 + 2 * (S + L) + 4 * (S + A + L) + 12 * A + 6) +
                               rl * (7 * (S + A + L) + (S + L) + 2 * S + 6 * A + 10 + 2 * D::H) +
                               D::kMaxTasks * L +  // BRAC
                               sample * (2 * S + A + 3);
    return b + floats * sizeof(float) + rl * A +
           128 * Arena::kAlign;  // alignment slack: < 128 buffers
  }

  // FOCAL is this trainer without the min-MI term: algo.name = "focal" turns the CLUB net off
  // whatever algo.use_club says, so the two are compared on identical data and seeds.
  // Offline PEARL likewise fixes its flags (baselines.md section 1).
  static config::AlgoConfig effective(config::AlgoConfig a) {
    if (a.name == "focal") a.use_club = false;
    if (a.name == "offpearl") {
      a.use_club = false;
      a.use_focal_cl = false;
      a.allow_backward_z = true;
    }
    return a;
  }

  Trainer(const config::Config& cfg, std::uint64_t seed)
      : cfg_(effective(cfg.algo)),
        pearl_(cfg.algo.name == "offpearl"),
        arena_("csro.trainer", arena_bytes()),
        encoder_(arena_, "encoder", adam(cfg.algo.context_lr)),
        pearl_encoder_(arena_, "pearl_encoder", adam(cfg.algo.context_lr)),
        club_(arena_, "club", adam(cfg.algo.context_lr)),
        policy_(arena_, "policy", adam(cfg.algo.policy_lr)),
        q1_(arena_, "q1", adam(cfg.algo.qf_lr)),
        q2_(arena_, "q2", adam(cfg.algo.qf_lr)),
        v_(arena_, "v", adam(cfg.algo.vf_lr)),
        v_target_(arena_, "v_target", adam(cfg.algo.vf_lr)),
        c_(arena_, "dual_critic", adam(cfg.algo.c_lr)),
        enc_tape_(arena_, "tape.encoder"),
        pearl_tape_(arena_, "tape.pearl_encoder"),
        club_tape_(arena_, "tape.club"),
        policy_tape_(arena_, "tape.policy"),
        q1_tape_(arena_, "tape.q1"),
        q2_tape_(arena_, "tape.q2"),
        q1_new_tape_(arena_, "tape.q1_new"),
        q2_new_tape_(arena_, "tape.q2_new"),
        v_tape_(arena_, "tape.v"),
        v_target_tape_(arena_, "tape.v_target", nn::TapeMode::inference),
        c_tape_(arena_, "tape.dual_critic"),
        c_policy_tape_(arena_, "tape.dual_critic_policy"),
        c_data_tape_(arena_, "tape.dual_critic_data", nn::TapeMode::inference),
        c_gp_tape_(arena_, "tape.dual_critic_gp"),
        extra_policy_tape_(arena_, "tape.extra_policy", nn::TapeMode::inference),
        eval_enc_tape_(arena_, "tape.eval_encoder", nn::TapeMode::inference),
        eval_pearl_tape_(arena_, "tape.eval_pearl_encoder", nn::TapeMode::inference),
        eval_policy_tape_(arena_, "tape.eval_policy", nn::TapeMode::inference),
        rng_tasks_(seed, "train.meta_batch", 0),
        rng_sample_(seed, "train.sample", 0),
        rng_noise_(seed, "train.policy_noise", 0) {
    Rng init(seed, "train.init", 0);
    encoder_.init(init);
    club_.init(init);
    policy_.init(init, nn::kPolicyHeadInitBound);
    q1_.init(init);
    q2_.init(init);
    v_.init(init);
    v_target_.copy_params_from(v_);  // spec 2: the target starts as an exact copy
    pearl_encoder_.init(init);       // last, so the other nets' initial weights do not depend on it
    c_.init(init);                   // (likewise)
    alpha_var_ = static_cast<float>(cfg.algo.alpha_init);
    allocate_buffers();
  }

  // One gradient step on the meta-batch drawn from `train` (one TaskBuffer per training task,
  // task_ids[i] its task index). No heap allocation.
  StepStats step(ThreadPool& pool, std::span<const TaskBuffer* const> train) noexcept {
    const int T = cfg_.meta_batch, N = cfg_.embedding_batch_size, B = cfg_.batch_size;
    const int ctx_rows = T * N, rl_rows = T * B;
    StepStats st;

    // 1-2. meta-batch without replacement, context batch, RL batch (spec 4 steps 1-2)
    draw_meta_batch(static_cast<int>(train.size()), T);
    for (int t = 0; t < T; ++t)
      sample_context(*train[static_cast<std::size_t>(batch_tasks_[t])], t, N);
    for (int t = 0; t < T; ++t)
      sample_rl(*train[static_cast<std::size_t>(batch_tasks_[t])], t, B, main_batch());

    // 3. encoder over the context; z_t = mean_j e_tj (offpearl: a sample of the task posterior)
    const float* e = nullptr;
    const float* pearl_out = nullptr;
    if (pearl_) {
      pearl_out = pearl_encoder_.forward(pool, ctx_, ctx_rows, pearl_tape_);
      losses::pog_posterior(T, N, L, pearl_out, var_, post_mu_, post_var_);
      for (int i = 0; i < T * L; ++i) {
        z_eps_[i] = rng_noise_.normal();
        z_[i] = post_mu_[i] + std::sqrt(post_var_[i]) * z_eps_[i];
      }
    } else {
      e = encoder_.forward(pool, ctx_, ctx_rows, enc_tape_);
      task_means(e, T, N, z_);
    }
    build_rl_inputs(T, B, main_batch(), z_, x_sz_, x_next_z_, x_saz_, x_sanz_);

    // policy on [s, sg z]: mean, clamped log-std, reparameterised sample
    const float* pout = policy_.forward(pool, x_sz_, rl_rows, policy_tape_);
    split_policy_output(pout, rl_rows, mean_, log_std_, clamped_);
    for (int i = 0; i < rl_rows * A; ++i) eps_[i] = rng_noise_.normal();
    kernels::active().tanh_gaussian_forward(rl_rows, A, mean_, log_std_, eps_, u_, a_new_, log_pi_);
    build_new_action_inputs(rl_rows, a_new_,
                            x_sanz_);  // [s, a~, z]: for the dual critic now and the Q nets in 11

    // 4. critics on the data actions, V on (s, z); 7. target V on (s', z), no gradient
    const float* q1 = q1_.forward(pool, x_saz_, rl_rows, q1_tape_);
    const float* q2 = q2_.forward(pool, x_saz_, rl_rows, q2_tape_);
    const float* v = v_.forward(pool, x_sz_, rl_rows, v_tape_);
    // 5-6. BRAC: the dual critic's c_iter steps, then the divergence estimate with the updated c
    if (cfg_.use_brac) {
      st.dual_critic_loss = dual_critic_step(pool, x_saz_, x_sanz_, rl_rows);
      for (int i = 1; i < cfg_.c_iter; ++i) {
        for (int t = 0; t < T; ++t)
          sample_rl(*train[static_cast<std::size_t>(batch_tasks_[t])], t, B, extra_batch());
        extra_policy_actions(pool, T, B);
        dual_critic_step(pool, x_extra_saz_, x_extra_sanz_, rl_rows);
      }
      const float* cd = c_.forward(pool, x_saz_, rl_rows, c_data_tape_);
      const float* cp = c_.forward(pool, x_sanz_, rl_rows, c_policy_tape_);
      st.divergence = losses::kl_dual_divergence(rl_rows, cd, cp, div_, grad_div_);
    }
    const float* vt = v_target_.forward(pool, x_next_z_, rl_rows, v_target_tape_);
    losses::q_target(rl_rows, rew_, done_, vt, static_cast<float>(cfg_.reward_scale),
                     static_cast<float>(cfg_.discount), y_);

    // 8. CLUB net: fit q_psi(e | s, a) to sg(e) (L_VD), before the encoder update
    if (cfg_.use_club) {
      const float* head = club_.forward(pool, ctx_sa_, ctx_rows, club_tape_);
      club_.zero_grad();
      st.vd_loss = losses::variational_fit(ctx_rows, L, e, head,
                                           static_cast<float>(cfg_.club_model_loss_weight), mu_,
                                           var_, club_scratch_, grad_head_);
      club_.backward(pool, club_tape_, grad_head_, nullptr);
      club_.adam_step(pool);
    }

    // 9. encoder gradients: L_minMI with the updated, frozen q_psi, plus L_maxMI through z
    // (offpearl: L_KL now, the Q loss's share after the Q backward in 10)
    if (pearl_) {
      pearl_encoder_.zero_grad();
      st.z_loss =
          losses::kl_to_prior(T, L, post_mu_, post_var_, static_cast<float>(cfg_.kl_prior_std),
                              static_cast<float>(cfg_.kl_lambda), grad_post_mu_, grad_post_var_);
    } else {
      encoder_zero_grad_and_mi_terms(pool, st, T, N, e);
    }

    // 10. Q update, then the encoder's Adam step (its gradients are L_minMI + L_maxMI only;
    // offpearl: L_KL + L_Q, through the z the Q nets were given)
    st.qf_loss = losses::twin_q(rl_rows, q1, q2, y_, grad_q1_, grad_q2_);
    q1_.zero_grad();
    q2_.zero_grad();
    q1_.backward(pool, q1_tape_, grad_q1_, pearl_ ? grad_x1_ : nullptr);
    q2_.backward(pool, q2_tape_, grad_q2_, pearl_ ? grad_x2_ : nullptr);
    q1_.adam_step(pool);
    q2_.adam_step(pool);
    if (pearl_) {
      add_q_gradient_to_posterior(T, B);
      losses::pog_backward(T, N, L, pearl_out, var_, post_mu_, post_var_, grad_post_mu_,
                           grad_post_var_, grad_head_);
      pearl_encoder_.backward(pool, pearl_tape_, grad_head_, nullptr);
      pearl_encoder_.adam_step(pool);
    } else {
      encoder_.adam_step(pool);
    }
    finish_step(pool, st, T, rl_rows, q1, v);
    return st;
  }

 private:
  // step 9 for csro/focal: the encoder's L_minMI and L_maxMI gradients (no Adam step yet)
  void encoder_zero_grad_and_mi_terms(ThreadPool& pool, StepStats& st, int T, int N,
                                      const float* e) noexcept {
    const int ctx_rows = T * N;
    encoder_.zero_grad();
    if (cfg_.use_club) {
      const float* head = club_.forward(pool, ctx_sa_, ctx_rows, club_tape_);
      losses::club_gaussian(ctx_rows, L, head, mu_, var_);
      st.club_loss = losses::club_upper_bound(T, N, L, e, mu_, var_,
                                              static_cast<float>(cfg_.club_loss_weight), grad_e_);
    } else {
      std::fill(grad_e_, grad_e_ + static_cast<std::ptrdiff_t>(ctx_rows) * L, 0.0f);
    }
    if (cfg_.use_focal_cl) {
      st.z_loss = losses::focal_distance_metric(T, L, z_, batch_task_ids_.data(),
                                                static_cast<float>(cfg_.z_loss_weight), grad_z_);
      // z_t = mean_j e_tj, so each e_tj receives grad_z_t / N
      const float inv_n = 1.0f / static_cast<float>(N);
      for (int t = 0; t < T; ++t)
        for (int j = 0; j < N; ++j)
          for (int d = 0; d < L; ++d)
            grad_e_[(static_cast<std::ptrdiff_t>(t) * N + j) * L + d] += grad_z_[t * L + d] * inv_n;
    }
    encoder_.backward(pool, enc_tape_, grad_e_, nullptr);
  }

  // offpearl: dL_Q/dz_t = sum over task t's rows of the Q nets' input gradients in the z columns,
  // then through z = mu + sqrt(var) * eps into the posterior's (mu_t, var_t) gradients
  void add_q_gradient_to_posterior(int T, int B) noexcept {
    constexpr int W = S + A + L;
    for (int t = 0; t < T; ++t)
      for (int d = 0; d < L; ++d) {
        double g = 0.0;
        for (int b = 0; b < B; ++b) {
          const std::ptrdiff_t k = static_cast<std::ptrdiff_t>(t) * B + b;
          g += static_cast<double>(grad_x1_[k * W + S + A + d]) + grad_x2_[k * W + S + A + d];
        }
        const int i = t * L + d;
        grad_post_mu_[i] += static_cast<float>(g);
        grad_post_var_[i] += static_cast<float>(
            g * z_eps_[i] / (2.0 * std::sqrt(static_cast<double>(post_var_[i]))));
      }
  }

  // steps 11-14, the same for every algorithm
  void finish_step(ThreadPool& pool, StepStats& st, int T, int rl_rows, const float* q1,
                   const float* v) noexcept {
    // 11. min Q on the new actions with the updated critics
    const float* q1n = q1_.forward(pool, x_sanz_, rl_rows, q1_new_tape_);
    const float* q2n = q2_.forward(pool, x_sanz_, rl_rows, q2_new_tape_);

    // 12. V update and the Polyak target
    st.vf_loss = losses::value(rl_rows, v, q1n, q2n, log_pi_, cfg_.max_entropy, grad_v_);
    v_.zero_grad();
    v_.backward(pool, v_tape_, grad_v_, nullptr);
    v_.adam_step(pool);
    v_target_.polyak_update(pool, v_, cfg_.soft_target_tau);

    // 13. policy update: through log pi, through min Q via a~, and the mean/log-std regularisers
    st.policy_loss = losses::policy(rl_rows, A, log_pi_, q1n, q2n, mean_, log_std_,
                                    static_cast<float>(cfg_.policy_mean_reg_weight),
                                    static_cast<float>(cfg_.policy_std_reg_weight), grad_log_pi_,
                                    grad_q1_, grad_q2_, reg_mean_, reg_log_std_);
    // the regulariser gradients were written into reg_*; the tanh-Gaussian backward writes grad_*
    q1_.backward_input(pool, q1_new_tape_, grad_q1_, grad_x1_);
    q2_.backward_input(pool, q2_new_tape_, grad_q2_, grad_x2_);
    for (int k = 0; k < rl_rows; ++k)
      for (int i = 0; i < A; ++i) {
        const std::ptrdiff_t col = static_cast<std::ptrdiff_t>(k) * (S + A + L) + S + i;
        grad_a_[k * A + i] = grad_x1_[col] + grad_x2_[col];
      }
    if (cfg_.use_brac) add_divergence_to_policy(pool, st, rl_rows);
    kernels::active().tanh_gaussian_backward(rl_rows, A, log_std_, eps_, a_new_, grad_a_,
                                             grad_log_pi_, grad_mean_, grad_log_std_);
    join_policy_grad(rl_rows);
    policy_.zero_grad();
    policy_.backward(pool, policy_tape_, grad_pout_, nullptr);
    policy_.adam_step(pool);
    // 14. alpha: dual ascent towards the target divergence (nothing to do without BRAC)
    if (cfg_.use_brac && cfg_.train_alpha)
      alpha_var_ += static_cast<float>(
          cfg_.alpha_lr * (static_cast<double>(st.divergence) - cfg_.target_divergence));
    st.alpha = alpha();

    summarize(st, T, rl_rows, q1, v);
  }

 public:
  // ---- the agent at meta-test time ---------------------------------------------------------
  // The z before any context: 0 (CSRO's agent), or for offpearl a draw from N(0, I) (PEARL's
  // clear_z, baselines.md 2.3).
  void prior_z(Rng& rng, float* z) const noexcept {
    for (int d = 0; d < L; ++d) z[d] = pearl_ ? rng.normal() : 0.0f;
  }
  // z = mean of the encoder over `rows` context rows (rows x C), or for offpearl a sample of the
  // posterior; the prior's z when rows == 0. Only offpearl draws from rng.
  void infer_z(ThreadPool& pool, const float* context, int rows, Rng& rng, float* z) noexcept {
    if (rows <= 0) return prior_z(rng, z);
    rows = std::min(rows, D::kMaxEvalContext);
    if (pearl_) {
      const float* out = pearl_encoder_.forward(pool, context, rows, eval_pearl_tape_);
      float mu[L], var[L];
      losses::pog_posterior(1, rows, L, out, eval_var_, mu, var);
      for (int d = 0; d < L; ++d) z[d] = mu[d] + std::sqrt(var[d]) * rng.normal();
      return;
    }
    const float* e = encoder_.forward(pool, context, rows, eval_enc_tape_);
    task_means(e, 1, rows, z);
  }
  // a = tanh(mean) (deterministic) or a tanh-Gaussian sample, for one observation.
  void act(ThreadPool& pool, const float* obs, const float* z, bool deterministic, Rng& rng,
           float* action) noexcept {
    float x[S + L];
    std::memcpy(x, obs, sizeof(float) * S);
    std::memcpy(x + S, z, sizeof(float) * L);
    const float* out = policy_.forward(pool, x, 1, eval_policy_tape_);
    if (deterministic) {
      kernels::active().tanh(A, out, action);
      return;
    }
    float ls[A], eps[A], u[A], logp;
    for (int i = 0; i < A; ++i) {
      ls[i] = std::clamp(out[A + i], kLogStdMin, kLogStdMax);
      eps[i] = rng.normal();
    }
    kernels::active().tanh_gaussian_forward(1, A, out, ls, eps, u, action, &logp);
  }

  // ---- checkpoints -------------------------------------------------------------------------
  // Every learned number and every RNG position, as named sections.
  template <class Put>
  void save_state(Put&& put) const {
    auto net = [&](const std::string& name, const auto& n) {
      std::vector<std::byte> p, o;
      n.save_params(p);
      n.save_optimizer(o);
      put(name + ".params", p);
      put(name + ".adam", o);
    };
    net("encoder", encoder_);
    if (pearl_) net("pearl_encoder", pearl_encoder_);  // only then: csro/focal files are unchanged
    net("club", club_);
    net("policy", policy_);
    net("q1", q1_);
    net("q2", q2_);
    net("v", v_);
    std::vector<std::byte> vt;
    v_target_.save_params(vt);
    put("v_target.params", vt);
    if (cfg_.use_brac) {  // only then: point-robot files are unchanged
      net("dual_critic", c_);
      std::vector<std::byte> a(sizeof alpha_var_);
      std::memcpy(a.data(), &alpha_var_, sizeof alpha_var_);
      put("alpha", a);
    }
    std::vector<std::byte> r;
    for (const Rng* g : {&rng_tasks_, &rng_sample_, &rng_noise_}) append_rng(r, g->state());
    put("rng", r);
  }
  template <class Get>
  void load_state(Get&& get, const std::string& source) {
    auto net = [&](const std::string& name, auto& n) {
      n.load_params(get(name + ".params"), source);
      n.load_optimizer(get(name + ".adam"), source);
    };
    net("encoder", encoder_);
    if (pearl_) net("pearl_encoder", pearl_encoder_);
    net("club", club_);
    net("policy", policy_);
    net("q1", q1_);
    net("q2", q2_);
    net("v", v_);
    v_target_.load_params(get("v_target.params"), source);
    if (cfg_.use_brac) {
      net("dual_critic", c_);
      const std::span<const std::byte> a = get("alpha");
      if (a.size() != sizeof alpha_var_)
        throw Error({.file = source,
                     .key = "alpha",
                     .expected = "4 bytes",
                     .found = std::to_string(a.size()) + " bytes"});
      std::memcpy(&alpha_var_, a.data(), sizeof alpha_var_);
    }
    const std::span<const std::byte> r = get("rng");
    if (r.size() != 3 * kRngStateBytes)
      throw Error({.file = source,
                   .key = "rng",
                   .expected = std::to_string(3 * kRngStateBytes) + " bytes",
                   .found = std::to_string(r.size()) + " bytes"});
    rng_tasks_ = Rng(read_rng(r.subspan(0, kRngStateBytes)));
    rng_sample_ = Rng(read_rng(r.subspan(kRngStateBytes, kRngStateBytes)));
    rng_noise_ = Rng(read_rng(r.subspan(2 * kRngStateBytes, kRngStateBytes)));
  }

  const Arena& arena() const noexcept { return arena_; }
  const Policy& policy() const noexcept { return policy_; }
  const Encoder& encoder() const noexcept { return encoder_; }
  // the z of the last step's meta-batch (T x L) and its task slots
  const float* last_z() const noexcept { return z_; }

 private:
  // Rng::State field by field (its padding bytes must not reach a file)
  static constexpr std::size_t kRngStateBytes = 2 * 4 + 2 * 8 + 4 * 4 + 4 + 4 + 4;
  static void append_rng(std::vector<std::byte>& out, const Rng::State& s) {
    auto put = [&](const auto& v) {
      const auto* p = reinterpret_cast<const std::byte*>(&v);
      out.insert(out.end(), p, p + sizeof v);
    };
    put(s.key[0]), put(s.key[1]), put(s.block), put(s.index);
    for (auto w : s.buffer) put(w);
    put(s.used), put(s.has_spare), put(s.spare_normal);
  }
  static Rng::State read_rng(std::span<const std::byte> in) {
    Rng::State s{};
    std::size_t pos = 0;
    auto get = [&](auto& v) {
      std::memcpy(&v, in.data() + pos, sizeof v);
      pos += sizeof v;
    };
    get(s.key[0]), get(s.key[1]), get(s.block), get(s.index);
    for (auto& w : s.buffer) get(w);
    get(s.used), get(s.has_spare), get(s.spare_normal);
    return s;
  }

  static nn::AdamConfig adam(double lr) {
    nn::AdamConfig c;
    c.lr = lr;
    return c;
  }

  template <class T>
  T* buf(std::size_t n, const char* what) {
    return arena_.alloc_zeroed<T>(n, what);
  }

  void allocate_buffers() {
    constexpr std::size_t ctx = D::kMaxCtxRows, rl = D::kMaxRlRows;
    ctx_ = buf<float>(ctx * C, "ctx");
    ctx_sa_ = buf<float>(ctx * D::kClubIn, "ctx_sa");
    mu_ = buf<float>(ctx * L, "club.mu");
    var_ = buf<float>(ctx * L, "club.var");
    club_scratch_ = buf<float>(ctx * 2 * L, "club.scratch");
    grad_head_ = buf<float>(ctx * 2 * L, "club.grad_head");
    grad_e_ = buf<float>(ctx * L, "encoder.grad_e");
    z_ = buf<float>(D::kMaxTasks * L, "z");
    grad_z_ = buf<float>(D::kMaxTasks * L, "grad_z");
    post_mu_ = buf<float>(D::kMaxTasks * L, "pearl.mu");
    post_var_ = buf<float>(D::kMaxTasks * L, "pearl.var");
    grad_post_mu_ = buf<float>(D::kMaxTasks * L, "pearl.grad_mu");
    grad_post_var_ = buf<float>(D::kMaxTasks * L, "pearl.grad_var");
    z_eps_ = buf<float>(D::kMaxTasks * L, "pearl.eps");
    eval_var_ = buf<float>(static_cast<std::size_t>(D::kMaxEvalContext) * L, "pearl.eval_var");
    obs_ = buf<float>(rl * S, "rl.obs");
    act_ = buf<float>(rl * A, "rl.act");
    rew_ = buf<float>(rl, "rl.rew");
    next_obs_ = buf<float>(rl * S, "rl.next_obs");
    done_ = buf<float>(rl, "rl.done");
    x_sz_ = buf<float>(rl * (S + L), "x.sz");
    x_next_z_ = buf<float>(rl * (S + L), "x.next_z");
    x_saz_ = buf<float>(rl * (S + A + L), "x.saz");
    x_sanz_ = buf<float>(rl * (S + A + L), "x.sanz");
    mean_ = buf<float>(rl * A, "pi.mean");
    log_std_ = buf<float>(rl * A, "pi.log_std");
    clamped_ = buf<std::uint8_t>(rl * A, "pi.clamped");
    eps_ = buf<float>(rl * A, "pi.eps");
    u_ = buf<float>(rl * A, "pi.u");
    a_new_ = buf<float>(rl * A, "pi.a");
    log_pi_ = buf<float>(rl, "pi.log_pi");
    y_ = buf<float>(rl, "q.target");
    grad_q1_ = buf<float>(rl, "grad.q1");
    grad_q2_ = buf<float>(rl, "grad.q2");
    grad_v_ = buf<float>(rl, "grad.v");
    grad_log_pi_ = buf<float>(rl, "grad.log_pi");
    grad_x1_ = buf<float>(rl * (S + A + L), "grad.x1");
    grad_x2_ = buf<float>(rl * (S + A + L), "grad.x2");
    grad_a_ = buf<float>(rl * A, "grad.a");
    grad_mean_ = buf<float>(rl * A, "grad.mean");
    grad_log_std_ = buf<float>(rl * A, "grad.log_std");
    reg_mean_ = buf<float>(rl * A, "grad.reg_mean");
    reg_log_std_ = buf<float>(rl * A, "grad.reg_log_std");
    grad_pout_ = buf<float>(rl * 2 * A, "grad.policy_out");
    x_c_ = buf<float>(3 * rl * (S + A + L), "brac.x_c");
    grad_c_ = buf<float>(3 * rl, "brac.grad_c");
    x_obs_ = buf<float>(rl * S, "brac.extra.obs");
    x_act_ = buf<float>(rl * A, "brac.extra.act");
    x_rew_ = buf<float>(rl, "brac.extra.rew");
    x_next_ = buf<float>(rl * S, "brac.extra.next_obs");
    x_done_ = buf<float>(rl, "brac.extra.done");
    x_extra_sz_ = buf<float>(rl * (S + L), "brac.extra.sz");
    x_extra_saz_ = buf<float>(rl * (S + A + L), "brac.extra.saz");
    x_extra_sanz_ = buf<float>(rl * (S + A + L), "brac.extra.sanz");
    x_mean_ = buf<float>(rl * A, "brac.extra.mean");
    x_log_std_ = buf<float>(rl * A, "brac.extra.log_std");
    x_eps_ = buf<float>(rl * A, "brac.extra.eps");
    x_u_ = buf<float>(rl * A, "brac.extra.u");
    x_anew_ = buf<float>(rl * A, "brac.extra.a");
    x_log_pi_ = buf<float>(rl, "brac.extra.log_pi");
    x_z_ = buf<float>(D::kMaxTasks * L, "brac.extra.z");
    div_ = buf<float>(rl, "brac.div");
    grad_div_ = buf<float>(rl, "brac.grad_div");
    grad_cdiv_ = buf<float>(rl, "brac.grad_cdiv");
    grad_xc_ = buf<float>(rl * (S + A + L), "brac.grad_x");
    gp_v_ = buf<float>(rl * (S + A + L), "brac.gp_v");
    gp_rho_a_ = buf<float>(rl * D::H, "brac.gp_rho_a");
    gp_rho_b_ = buf<float>(rl * D::H, "brac.gp_rho_b");
    ones_ = buf<float>(rl, "brac.ones");
    std::fill(ones_, ones_ + rl, 1.0f);
    rows_ = buf<std::uint32_t>(std::max<std::size_t>(D::kMaxContext, D::kMaxBatch), "rows");
    s_obs_ =
        buf<float>(static_cast<std::size_t>(std::max(D::kMaxContext, D::kMaxBatch)) * S, "s.obs");
    s_act_ =
        buf<float>(static_cast<std::size_t>(std::max(D::kMaxContext, D::kMaxBatch)) * A, "s.act");
    s_rew_ = buf<float>(static_cast<std::size_t>(std::max(D::kMaxContext, D::kMaxBatch)), "s.rew");
    s_next_ =
        buf<float>(static_cast<std::size_t>(std::max(D::kMaxContext, D::kMaxBatch)) * S, "s.next");
    s_done_ =
        buf<float>(static_cast<std::size_t>(std::max(D::kMaxContext, D::kMaxBatch)), "s.done");
  }

  // Partial Fisher-Yates over the training slots with the meta-batch stream (mb_replace = false).
  void draw_meta_batch(int n_train, int T) noexcept {
    for (int i = 0; i < n_train; ++i) perm_[i] = i;
    for (int i = 0; i < T; ++i) {
      const int j = i + static_cast<int>(rng_tasks_.below(static_cast<std::uint32_t>(n_train - i)));
      std::swap(perm_[i], perm_[j]);
      batch_tasks_[i] = perm_[i];
      batch_task_ids_[i] = perm_[i];
    }
  }

  BatchOut sample_into() const noexcept {
    return BatchOut{s_obs_, s_act_, s_rew_, s_next_, s_done_, rows_};
  }

  // context rows [s, a, r (, s')] and the CLUB input (s, a) for task slot t
  void sample_context(const TaskBuffer& buffer, int t, int N) noexcept {
    buffer.sample(rng_sample_, static_cast<std::size_t>(N), sample_into());
    for (int j = 0; j < N; ++j) {
      float* row = ctx_ + (static_cast<std::ptrdiff_t>(t) * N + j) * C;
      std::memcpy(row, s_obs_ + j * S, sizeof(float) * S);
      std::memcpy(row + S, s_act_ + j * A, sizeof(float) * A);
      row[S + A] = s_rew_[j];
      if constexpr (D::kNextObs) std::memcpy(row + S + A + 1, s_next_ + j * S, sizeof(float) * S);
      std::memcpy(ctx_sa_ + (static_cast<std::ptrdiff_t>(t) * N + j) * D::kClubIn, row,
                  sizeof(float) * D::kClubIn);
    }
  }

  // where an RL batch goes: the step's batch, or the dual critic's extra batches (step 5)
  struct RlBatch {
    float *obs, *act, *rew, *next_obs, *done;
  };
  RlBatch main_batch() const noexcept { return {obs_, act_, rew_, next_obs_, done_}; }
  RlBatch extra_batch() const noexcept { return {x_obs_, x_act_, x_rew_, x_next_, x_done_}; }

  void sample_rl(const TaskBuffer& buffer, int t, int B, const RlBatch& to) noexcept {
    buffer.sample(rng_sample_, static_cast<std::size_t>(B), sample_into());
    const std::ptrdiff_t k0 = static_cast<std::ptrdiff_t>(t) * B;
    std::memcpy(to.obs + k0 * S, s_obs_, sizeof(float) * B * S);
    std::memcpy(to.act + k0 * A, s_act_, sizeof(float) * B * A);
    std::memcpy(to.rew + k0, s_rew_, sizeof(float) * B);
    std::memcpy(to.next_obs + k0 * S, s_next_, sizeof(float) * B * S);
    std::memcpy(to.done + k0, s_done_, sizeof(float) * B);
  }

  float alpha() const noexcept {
    return cfg_.use_brac ? std::clamp(alpha_var_, 0.0f, static_cast<float>(cfg_.alpha_max)) : 0.0f;
  }

  // One Adam step of the dual critic on L_c (spec 3.5): rows [s, a_b, z] and [s, a~, z] given,
  // the interpolated [s, a~ + u (a_b - a~), z] with u ~ U(0, 1) built here; a~ and z detached.
  float dual_critic_step(ThreadPool& pool, const float* x_data, const float* x_policy,
                         int rows) noexcept {
    constexpr int W = S + A + L;
    const std::ptrdiff_t block = static_cast<std::ptrdiff_t>(rows) * W;
    std::memcpy(x_c_, x_data, sizeof(float) * block);
    std::memcpy(x_c_ + block, x_policy, sizeof(float) * block);
    float* interp = x_c_ + 2 * block;
    std::memcpy(interp, x_policy, sizeof(float) * block);
    for (int k = 0; k < rows; ++k) {
      const float u = rng_noise_.uniform();
      for (int i = 0; i < A; ++i) {
        const std::ptrdiff_t col = static_cast<std::ptrdiff_t>(k) * W + S + i;
        interp[col] = x_policy[col] + u * (x_data[col] - x_policy[col]);
      }
    }
    const float* c = c_.forward(pool, x_c_, 3 * rows, c_tape_);
    constexpr float kGpWeight = 5.0f;  // spec 3.5
    const bool true_gp = cfg_.true_gradient_penalty;
    float loss = losses::dual_critic(rows, c, c + rows, c + 2 * rows, true_gp ? 0.0f : kGpWeight,
                                     grad_c_, grad_c_ + rows, grad_c_ + 2 * rows);
    c_.zero_grad();
    c_.backward(pool, c_tape_, grad_c_, nullptr);
    if (true_gp) {
      // ||dc/da|| at the interpolated actions: dc/dx from a backward with dy = 1, then the
      // penalty's weight gradient through it (MlpCore::input_gradient_backward)
      c_.forward(pool, interp, rows, c_gp_tape_);
      c_.backward_input(pool, c_gp_tape_, ones_, grad_xc_);
      loss += losses::input_gradient_penalty(rows, W, S, A, grad_xc_, kGpWeight, gp_v_);
      c_.core().input_gradient_backward(c_gp_tape_.core(), gp_v_, gp_rho_a_, gp_rho_b_);
    }
    c_.adam_step(pool);
    return loss;
  }

  // The extra batch's rows for the dual critic: z as in this step (offpearl: a fresh posterior
  // sample, as the reference redraws it), a~ sampled from the current policy.
  void extra_policy_actions(ThreadPool& pool, int T, int B) noexcept {
    const float* z = z_;
    if (pearl_) {
      for (int i = 0; i < T * L; ++i)
        x_z_[i] = post_mu_[i] + std::sqrt(post_var_[i]) * rng_noise_.normal();
      z = x_z_;
    }
    const int rows = T * B;
    build_rl_inputs(T, B, extra_batch(), z, x_extra_sz_, nullptr, x_extra_saz_, x_extra_sanz_);
    const float* out = policy_.forward(pool, x_extra_sz_, rows, extra_policy_tape_);
    split_policy_output(out, rows, x_mean_, x_log_std_, nullptr);
    for (int i = 0; i < rows * A; ++i) x_eps_[i] = rng_noise_.normal();
    kernels::active().tanh_gaussian_forward(rows, A, x_mean_, x_log_std_, x_eps_, x_u_, x_anew_,
                                            x_log_pi_);
    build_new_action_inputs(rows, x_anew_, x_extra_sanz_);
  }

  // L_pi += sg(alpha) * mean_k D_k: its gradient reaches a~ through c(s, a~, z) (spec 3.9)
  void add_divergence_to_policy(ThreadPool& pool, StepStats& st, int rows) noexcept {
    constexpr int W = S + A + L;
    const float a = alpha();
    st.policy_loss += a * st.divergence;
    const float scale = a / static_cast<float>(rows);
    for (int k = 0; k < rows; ++k) grad_cdiv_[k] = scale * grad_div_[k];
    c_.backward_input(pool, c_policy_tape_, grad_cdiv_, grad_xc_);
    for (int k = 0; k < rows; ++k)
      for (int i = 0; i < A; ++i)
        grad_a_[k * A + i] += grad_xc_[static_cast<std::ptrdiff_t>(k) * W + S + i];
  }

  // out_t = mean_j e_tj, summed in j order then scaled by 1/N (reference: torch.mean)
  static void task_means(const float* e, int T, int N, float* out) noexcept {
    for (int t = 0; t < T; ++t) {
      float* o = out + t * L;
      std::fill(o, o + L, 0.0f);
      for (int j = 0; j < N; ++j) {
        const float* row = e + (static_cast<std::ptrdiff_t>(t) * N + j) * L;
        for (int d = 0; d < L; ++d) o[d] += row[d];
      }
      const float inv = 1.0f / static_cast<float>(N);
      for (int d = 0; d < L; ++d) o[d] *= inv;
    }
  }

  // [s, z], [s', z], [s, a_b, z] rows, z_t repeated over task t's B rows
  // The nets' input rows of an RL batch, z_t (z: T x L) repeated over task t's B rows:
  // [s, z] -> sz, [s', z] -> next_z (skipped when nullptr), [s, a_b, z] -> saz and a copy into
  // sanz, whose action columns build_new_action_inputs fills with a~.
  void build_rl_inputs(int T, int B, const RlBatch& from, const float* z_all, float* sz_out,
                       float* next_z, float* saz_out, float* sanz_out) noexcept {
    for (int t = 0; t < T; ++t) {
      const float* z = z_all + t * L;
      for (int b = 0; b < B; ++b) {
        const std::ptrdiff_t k = static_cast<std::ptrdiff_t>(t) * B + b;
        float* sz = sz_out + k * (S + L);
        std::memcpy(sz, from.obs + k * S, sizeof(float) * S);
        std::memcpy(sz + S, z, sizeof(float) * L);
        if (next_z) {
          float* nz = next_z + k * (S + L);
          std::memcpy(nz, from.next_obs + k * S, sizeof(float) * S);
          std::memcpy(nz + S, z, sizeof(float) * L);
        }
        float* saz = saz_out + k * (S + A + L);
        std::memcpy(saz, from.obs + k * S, sizeof(float) * S);
        std::memcpy(saz + S, from.act + k * A, sizeof(float) * A);
        std::memcpy(saz + S + A, z, sizeof(float) * L);
        std::memcpy(sanz_out + k * (S + A + L), saz, sizeof(float) * (S + A + L));
      }
    }
  }

  static void build_new_action_inputs(int rows, const float* a_new, float* sanz) noexcept {
    for (int k = 0; k < rows; ++k)
      std::memcpy(sanz + static_cast<std::ptrdiff_t>(k) * (S + A + L) + S, a_new + k * A,
                  sizeof(float) * A);
  }

  // the policy's 2A outputs -> mean (A) and log-std clamped to [-20, 0] (A); clamped (optional)
  // marks where the clamp cut, so no gradient flows there
  static void split_policy_output(const float* out, int rows, float* mean, float* log_std,
                                  std::uint8_t* clamped) noexcept {
    for (int k = 0; k < rows; ++k) {
      for (int i = 0; i < A; ++i) {
        mean[k * A + i] = out[k * 2 * A + i];
        const float raw = out[k * 2 * A + A + i];
        const float c = std::clamp(raw, kLogStdMin, kLogStdMax);
        log_std[k * A + i] = c;
        if (clamped) clamped[k * A + i] = c != raw;
      }
    }
  }

  // d L / d policy output: [d mean | d log-std], with no gradient through a clamped log-std
  void join_policy_grad(int rows) noexcept {
    for (int k = 0; k < rows; ++k) {
      for (int i = 0; i < A; ++i) {
        const int e = k * A + i;
        grad_pout_[k * 2 * A + i] = grad_mean_[e] + reg_mean_[e];
        grad_pout_[k * 2 * A + A + i] = clamped_[e] ? 0.0f : grad_log_std_[e] + reg_log_std_[e];
      }
    }
    std::fill(reg_mean_, reg_mean_ + static_cast<std::ptrdiff_t>(rows) * A, 0.0f);
    std::fill(reg_log_std_, reg_log_std_ + static_cast<std::ptrdiff_t>(rows) * A, 0.0f);
  }

  void summarize(StepStats& st, int T, int rows, const float* q1, const float* v) const noexcept {
    double q = 0, vv = 0, lp = 0, m = 0, ls = 0, za = 0;
    for (int k = 0; k < rows; ++k) {
      q += q1[k];
      vv += v[k];
      lp += log_pi_[k];
    }
    for (int i = 0; i < rows * A; ++i) {
      m += mean_[i];
      ls += log_std_[i];
    }
    for (int i = 0; i < T * L; ++i) za += std::abs(z_[i]);
    st.q_mean = static_cast<float>(q / rows);
    st.v_mean = static_cast<float>(vv / rows);
    st.log_pi_mean = static_cast<float>(lp / rows);
    st.policy_mean = static_cast<float>(m / (rows * A));
    st.policy_log_std = static_cast<float>(ls / (rows * A));
    st.z_mean_abs = static_cast<float>(za / (T * L));
  }

  config::AlgoConfig cfg_;
  bool pearl_;  // algo.name == "offpearl"
  Arena arena_;
  Encoder encoder_;
  PearlEncoder pearl_encoder_;
  ClubNet club_;
  Policy policy_;
  QNet q1_, q2_;
  VNet v_, v_target_;
  QNet c_;  // the BRAC dual critic c(s, a, z): the Q nets' shape (spec 2)
  typename Encoder::template Tape<D::kMaxCtxRows> enc_tape_;
  typename PearlEncoder::template Tape<D::kMaxCtxRows> pearl_tape_;
  typename ClubNet::template Tape<D::kMaxCtxRows> club_tape_;
  typename Policy::template Tape<D::kMaxRlRows> policy_tape_;
  typename QNet::template Tape<D::kMaxRlRows> q1_tape_, q2_tape_, q1_new_tape_, q2_new_tape_;
  typename VNet::template Tape<D::kMaxRlRows> v_tape_, v_target_tape_;
  typename QNet::template Tape<3 * D::kMaxRlRows> c_tape_;
  typename QNet::template Tape<D::kMaxRlRows> c_policy_tape_, c_data_tape_, c_gp_tape_;
  typename Policy::template Tape<D::kMaxRlRows> extra_policy_tape_;
  typename Encoder::template Tape<D::kMaxEvalContext> eval_enc_tape_;
  typename PearlEncoder::template Tape<D::kMaxEvalContext> eval_pearl_tape_;
  typename Policy::template Tape<1> eval_policy_tape_;
  Rng rng_tasks_, rng_sample_, rng_noise_;

  std::array<int, 1024> perm_{};
  std::array<int, D::kMaxTasks> batch_tasks_{};
  std::array<std::int32_t, D::kMaxTasks> batch_task_ids_{};
  float *ctx_ = nullptr, *ctx_sa_ = nullptr, *mu_ = nullptr, *var_ = nullptr;
  float *club_scratch_ = nullptr, *grad_head_ = nullptr, *grad_e_ = nullptr;
  float *z_ = nullptr, *grad_z_ = nullptr;
  float *post_mu_ = nullptr, *post_var_ = nullptr, *grad_post_mu_ = nullptr,
        *grad_post_var_ = nullptr;
  float *z_eps_ = nullptr, *eval_var_ = nullptr;
  float *obs_ = nullptr, *act_ = nullptr, *rew_ = nullptr, *next_obs_ = nullptr, *done_ = nullptr;
  float *x_sz_ = nullptr, *x_next_z_ = nullptr, *x_saz_ = nullptr, *x_sanz_ = nullptr;
  float *mean_ = nullptr, *log_std_ = nullptr, *eps_ = nullptr, *u_ = nullptr, *a_new_ = nullptr;
  std::uint8_t* clamped_ = nullptr;
  float *log_pi_ = nullptr, *y_ = nullptr;
  float *grad_q1_ = nullptr, *grad_q2_ = nullptr, *grad_v_ = nullptr, *grad_log_pi_ = nullptr;
  float *grad_x1_ = nullptr, *grad_x2_ = nullptr, *grad_a_ = nullptr;
  float *grad_mean_ = nullptr, *grad_log_std_ = nullptr, *reg_mean_ = nullptr,
        *reg_log_std_ = nullptr;
  float* grad_pout_ = nullptr;
  float alpha_var_ = 0.0f;  // BRAC alpha before clipping
  float *x_c_ = nullptr, *grad_c_ = nullptr;
  float *x_obs_ = nullptr, *x_act_ = nullptr, *x_rew_ = nullptr, *x_next_ = nullptr,
        *x_done_ = nullptr;
  float *x_extra_sz_ = nullptr, *x_extra_saz_ = nullptr, *x_extra_sanz_ = nullptr;
  float *x_mean_ = nullptr, *x_log_std_ = nullptr, *x_eps_ = nullptr, *x_u_ = nullptr,
        *x_anew_ = nullptr;
  float *x_log_pi_ = nullptr, *x_z_ = nullptr;
  float *div_ = nullptr, *grad_div_ = nullptr, *grad_cdiv_ = nullptr, *grad_xc_ = nullptr;
  float *gp_v_ = nullptr, *gp_rho_a_ = nullptr, *gp_rho_b_ = nullptr, *ones_ = nullptr;
  std::uint32_t* rows_ = nullptr;
  float *s_obs_ = nullptr, *s_act_ = nullptr, *s_rew_ = nullptr, *s_next_ = nullptr,
        *s_done_ = nullptr;
};

}  // namespace csro::meta
