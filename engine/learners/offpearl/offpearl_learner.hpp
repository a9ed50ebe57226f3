// Offline PEARL (algo.name = "offpearl", ../shared/spec/baselines.md 2.2): PEARL's probabilistic
// encoder on the same actor-critic as CSRO. 2L outputs per context row, a product of Gaussians per
// task, z sampled from it; the encoder learns from kl_lambda * KL(posterior || N(0, s_p^2)) and
// from the Q loss (Q1 and Q2 see z with its gradient; V, the policy and the target V see it
// detached). No CLUB and no FOCAL term; its Z Loss column logs L_KL, the CLUB columns stay 0.
#pragma once

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <span>
#include <string>

#include "engine/config/schema.hpp"
#include "engine/core/rng.hpp"
#include "engine/core/thread_pool.hpp"
#include "engine/data/dataset.hpp"
#include "engine/learners/actor_critic.hpp"
#include "engine/learners/context_encoder.hpp"
#include "engine/learners/csro/club.hpp"
#include "engine/learners/gaussian_posterior.hpp"
#include "engine/learners/learner.hpp"
#include "engine/learners/meta_batch.hpp"
#include "engine/memory/arena.hpp"

namespace csro::learners {

template <class D_>
class OffPearlLearner {
 public:
  using Dims = D_;
  using D = D_;
  static constexpr int S = D::S, A = D::A, L = D::L;
  static constexpr auto kColumns = kRlkitColumns;
  using Stats = RlkitStats;
  using Encoder = GaussianProduct<D>;

  static void check_config(const config::Config& cfg, const std::string& file) {
    check_sizes<D>(cfg, file);
  }

  // The arena's size: a dry run of the allocations on a counting arena (the seed only keys the
  // RNG streams, which live outside the arena).
  static std::size_t arena_bytes(const config::Config& cfg) {
    return Arena::measure("learner.offpearl", [&](Arena& a) { Parts p(a, cfg.algo, 0); });
  }

  OffPearlLearner(const config::Config& cfg, std::uint64_t seed)
      : cfg_(cfg.algo),
        arena_("learner.offpearl", arena_bytes(cfg)),
        p_(arena_, cfg_, seed),
        noise_(seed, "train.policy_noise", 0) {
    Rng init(seed, "train.init", 0);  // in the order of learner.hpp
    MeanEncoder<D>::Net::skip_init(init);
    Club<D>::Net::skip_init(init);
    p_.ac.sac.init(init);
    p_.encoder.net().init(init);
    p_.ac.init_brac(init);
  }

  Stats step(ThreadPool& pool, std::span<const TaskBuffer* const> train) noexcept {
    const int T = cfg_.meta_batch, N = cfg_.embedding_batch_size, B = cfg_.batch_size;
    const int rl_rows = T * B;
    Stats st;
    MetaBatch<D>& batch = p_.batch;

    // 1-2. meta-batch without replacement, context batch, RL batch
    batch.sample_step(train, T, N, B);

    // 3. the task posteriors and a sample z of each; BRAC's extra batches get fresh samples, as
    // the reference redraws them
    p_.encoder.encode(pool, batch.context(), T, N, noise_);
    p_.ac.prepare(
        pool, T, B, batch.rl(), p_.encoder.z(), noise_,
        [&](const rl::RlBatch& to) { batch.sample_rl(train, T, B, to); },
        [&] {
          for (int i = 0; i < T * L; ++i)
            p_.extra_z[i] = p_.encoder.mu()[i] + std::sqrt(p_.encoder.var()[i]) * noise_.normal();
          return static_cast<const float*>(p_.extra_z);
        },
        st);

    // 9. L_KL now, the Q loss's share after the Q backward
    p_.encoder.net().zero_grad();
    st.z_loss = losses::kl_to_prior(
        T, L, p_.encoder.mu(), p_.encoder.var(), static_cast<float>(cfg_.kl_prior_std),
        static_cast<float>(cfg_.kl_lambda), p_.encoder.grad_mu(), p_.encoder.grad_var());

    // 10. Q update with z's gradient, then the encoder's step on L_KL + L_Q
    st.qf_loss = p_.ac.sac.update_q(pool, rl_rows, true);
    add_q_gradient_to_posterior(T, B);
    p_.encoder.backward(pool, T, N);
    p_.encoder.net().adam_step(pool);

    // 11-14
    p_.ac.finish(pool, rl_rows, st);
    st.z_mean_abs = mean_abs(p_.encoder.z(), T * L);
    return st;
  }

  // ---- the agent at meta-test time ---------------------------------------------------------
  // The z before any context: a draw from N(0, I) (PEARL's clear_z, baselines.md 2.3).
  void prior_z(Rng& rng, float* z) const noexcept {
    for (int d = 0; d < L; ++d) z[d] = rng.normal();
  }
  // a sample of the posterior of `rows` context rows; the prior's z when rows == 0
  void infer_z(ThreadPool& pool, const float* context, int rows, Rng& rng, float* z) noexcept {
    if (rows <= 0) return prior_z(rng, z);
    p_.encoder.infer(pool, context, std::min(rows, D::kMaxEvalContext), rng, z);
  }
  void act(ThreadPool& pool, const float* obs, const float* z, bool deterministic, Rng& rng,
           float* action) noexcept {
    p_.ac.sac.act(pool, obs, z, deterministic, rng, action);
  }

  // ---- checkpoints -------------------------------------------------------------------------
  template <class Put>
  void save_state(Put&& put) const {
    Sac::put_net(put, "pearl_encoder", p_.encoder.net());
    p_.ac.save_state(put);
    put("rng", p_.batch.streams_section(noise_));
  }
  template <class Get>
  void load_state(Get&& get, const std::string& source) {
    Sac::get_net(get, "pearl_encoder", p_.encoder.net(), source);
    p_.ac.load_state(get, source);
    p_.batch.load_streams_section(get("rng"), noise_, source);
  }

  const Arena& arena() const noexcept { return arena_; }
  const float* last_z() const noexcept { return p_.encoder.z(); }

 private:
  using Sac = typename ActorCritic<D>::Sac;

  struct Parts {
    Parts(Arena& a, const config::AlgoConfig& c, std::uint64_t seed)
        : batch(a, seed),
          encoder(a, Sac::adam(c.context_lr)),
          ac(a, c),
          extra_z(a.alloc_zeroed<float>(std::size_t{D::kMaxTasks} * L, "pearl.extra_z")) {}
    MetaBatch<D> batch;
    Encoder encoder;
    ActorCritic<D> ac;
    float* extra_z;
  };

  // dL_Q/dz_t = sum over task t's rows of the Q nets' input gradients in the z columns, then
  // through z = mu + sqrt(var) eps into the posterior's gradients
  void add_q_gradient_to_posterior(int T, int B) noexcept {
    for (int t = 0; t < T; ++t)
      for (int d = 0; d < L; ++d)
        p_.encoder.add_z_gradient(t * L + d, p_.ac.sac.z_gradient(t, d, B));
  }

  config::AlgoConfig cfg_;
  Arena arena_;
  Parts p_;
  Rng noise_;  // "train.policy_noise": z's and a~'s eps, and the dual critic's interpolation
};

}  // namespace csro::learners
