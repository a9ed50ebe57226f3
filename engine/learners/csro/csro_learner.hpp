// CSRO (../shared/spec/csro-algorithm.md section 4): one gradient step, over compile-time sizes.
//
//   context batch (T x N rows) -> encoder e -> z_t = mean_j e_tj
//   CLUB net q_psi: L_VD step (on sg(e))       -> then frozen for L_minMI
//   encoder: L_maxMI(z) + L_minMI(e)
//   RL batch (T x B rows): twin Q, V with a Polyak target, tanh-Gaussian policy; z detached
//
// FOCAL is this learner with the min-MI term off (use_club = false; registry.hpp), so the two
// are compared on identical data and seeds.
//
// What the reference computes twice with the same result is computed once here: it runs the
// encoder five times per step, but the encoder's parameters only change at the Adam step in 10,
// so steps 3 and 9 see the same e (and the extra dual-critic batches of step 5 reuse z).
//
// Memory: one arena, sized by a dry run of the constructor's allocations (Arena::measure) for the
// compile-time maxima (Dims); step() makes no heap allocation.
#pragma once

#include <algorithm>
#include <array>
#include <cstdint>
#include <span>
#include <string>

#include "engine/config/schema.hpp"
#include "engine/core/error.hpp"
#include "engine/core/rng.hpp"
#include "engine/core/thread_pool.hpp"
#include "engine/data/dataset.hpp"
#include "engine/learners/actor_critic.hpp"
#include "engine/learners/context_encoder.hpp"
#include "engine/learners/csro/club.hpp"
#include "engine/learners/csro/mi_losses.hpp"
#include "engine/learners/learner.hpp"
#include "engine/learners/meta_batch.hpp"
#include "engine/memory/arena.hpp"

namespace csro::learners {

template <class D_>
class CsroLearner {
 public:
  using Dims = D_;
  using D = D_;
  static constexpr int L = D::L;
  static constexpr auto kColumns = kRlkitColumns;
  using Stats = RlkitStats;
  using Encoder = MeanEncoder<D>;

  static void check_config(const config::Config& cfg, const std::string& file) {
    check_sizes<D>(cfg, file);
    if (cfg.algo.allow_backward_z)
      throw Error({.file = file,
                   .key = "algo.allow_backward_z",
                   .expected = "false for csro and focal (z is detached from the RL losses, spec 4;"
                               " offpearl trains its encoder through Q)",
                   .found = "true"});
  }

  // The arena's size: a dry run of the allocations on a counting arena (the seed only keys the
  // RNG streams, which live outside the arena).
  static std::size_t arena_bytes(const config::Config& cfg) {
    return Arena::measure("learner.csro", [&](Arena& a) { Parts p(a, cfg.algo, 0); });
  }

  CsroLearner(const config::Config& cfg, std::uint64_t seed)
      : cfg_(cfg.algo),
        club_negatives_(losses::club_negatives_of(cfg.algo.club_negatives)),
        arena_("learner.csro", arena_bytes(cfg)),
        p_(arena_, cfg_, seed),
        noise_(seed, "train.policy_noise", 0) {
    Rng init(seed, "train.init", 0);  // in the order of learner.hpp
    p_.encoder.net().init(init);
    p_.club.net().init(init);
    p_.ac.sac.init(init);
    GaussianProduct<D>::Net::skip_init(init);
    p_.ac.init_brac(init);
  }

  // One gradient step on the meta-batch drawn from `train` (one TaskBuffer per training task).
  Stats step(ThreadPool& pool, std::span<const TaskBuffer* const> train) noexcept {
    const int T = cfg_.meta_batch, N = cfg_.embedding_batch_size, B = cfg_.batch_size;
    const int ctx_rows = T * N, rl_rows = T * B;
    Stats st;
    MetaBatch<D>& batch = p_.batch;

    // 1-2. meta-batch without replacement, context batch, RL batch
    batch.sample_step(train, T, N, B);

    // 3. encoder over the context; z_t = mean_j e_tj; then 3-7 of the actor-critic
    const float* e = p_.encoder.encode(pool, batch.context(), T, N);
    p_.ac.prepare(
        pool, T, B, batch.rl(), p_.encoder.z(), noise_,
        [&](const rl::RlBatch& to) { batch.sample_rl(train, T, B, to); },
        [&] { return p_.encoder.z(); }, st);

    // 8. CLUB net: fit q_psi(e | s, a) to sg(e) (L_VD), before the encoder update
    if (cfg_.use_club)
      st.vd_loss = p_.club.fit(pool, batch.context_sa(), e, ctx_rows,
                               static_cast<float>(cfg_.club_model_loss_weight));

    // 9. encoder gradients: L_minMI with the updated, frozen q_psi, plus L_maxMI through z
    p_.encoder.net().zero_grad();
    float* grad_e = p_.encoder.grad_e();
    if (cfg_.use_club)
      st.club_loss =
          p_.club.upper_bound(pool, batch.context_sa(), e, T, N,
                              static_cast<float>(cfg_.club_loss_weight), club_negatives_, grad_e);
    else
      std::fill(grad_e, grad_e + static_cast<std::ptrdiff_t>(ctx_rows) * L, 0.0f);
    if (cfg_.use_focal_cl) st.z_loss = add_distance_metric(T, N, grad_e);
    p_.encoder.backward(pool);

    // 10. Q update (z detached), then the encoder's Adam step (its gradients are L_minMI +
    // L_maxMI only)
    st.qf_loss = p_.ac.sac.update_q(pool, rl_rows, false);
    p_.encoder.net().adam_step(pool);

    // 11-14
    p_.ac.finish(pool, rl_rows, st);
    st.z_mean_abs = mean_abs(p_.encoder.z(), T * L);
    return st;
  }

  // ---- the agent at meta-test time ---------------------------------------------------------
  // The z before any context: 0.
  void prior_z(Rng&, float* z) const noexcept { std::fill(z, z + L, 0.0f); }
  // z = mean of the encoder over `rows` context rows (rows x C); the prior's when rows == 0.
  void infer_z(ThreadPool& pool, const float* context, int rows, Rng& rng, float* z) noexcept {
    if (rows <= 0) return prior_z(rng, z);
    p_.encoder.infer(pool, context, std::min(rows, D::kMaxEvalContext), z);
  }
  void act(ThreadPool& pool, const float* obs, const float* z, bool deterministic, Rng& rng,
           float* action) noexcept {
    p_.ac.sac.act(pool, obs, z, deterministic, rng, action);
  }

  // ---- checkpoints -------------------------------------------------------------------------
  template <class Put>
  void save_state(Put&& put) const {
    Sac::put_net(put, "encoder", p_.encoder.net());
    Sac::put_net(put, "club", p_.club.net());
    p_.ac.save_state(put);
    put("rng", p_.batch.streams_section(noise_));
  }
  template <class Get>
  void load_state(Get&& get, const std::string& source) {
    Sac::get_net(get, "encoder", p_.encoder.net(), source);
    Sac::get_net(get, "club", p_.club.net(), source);
    p_.ac.load_state(get, source);
    p_.batch.load_streams_section(get("rng"), noise_, source);
  }

  const Arena& arena() const noexcept { return arena_; }
  const typename Encoder::Net& encoder() const noexcept { return p_.encoder.net(); }
  const auto& policy() const noexcept { return p_.ac.sac.policy(); }
  // the z of the last step's meta-batch (T x L)
  const float* last_z() const noexcept { return p_.encoder.z(); }

 private:
  using Sac = typename ActorCritic<D>::Sac;

  // Everything on the arena, in one place so the arena's size is a dry run of this constructor.
  struct Parts {
    Parts(Arena& a, const config::AlgoConfig& c, std::uint64_t seed)
        : batch(a, seed),
          encoder(a, Sac::adam(c.context_lr)),
          club(a, Sac::adam(c.context_lr)),
          ac(a, c),
          grad_z(a.alloc_zeroed<float>(std::size_t{D::kMaxTasks} * L, "grad_z")) {}
    MetaBatch<D> batch;
    Encoder encoder;
    Club<D> club;
    ActorCritic<D> ac;
    float* grad_z;
  };

  // L_maxMI (the FOCAL distance metric) on z; z_t = mean_j e_tj, so each e_tj receives
  // grad_z_t / N
  float add_distance_metric(int T, int N, float* grad_e) noexcept {
    const float loss = losses::focal_distance_metric(
        T, L, p_.encoder.z(), p_.batch.tasks(), static_cast<float>(cfg_.z_loss_weight), p_.grad_z);
    const float inv_n = 1.0f / static_cast<float>(N);
    for (int t = 0; t < T; ++t)
      for (int j = 0; j < N; ++j)
        for (int d = 0; d < L; ++d)
          grad_e[(static_cast<std::ptrdiff_t>(t) * N + j) * L + d] += p_.grad_z[t * L + d] * inv_n;
    return loss;
  }

  config::AlgoConfig cfg_;
  losses::ClubNegatives club_negatives_;  // algo.club_negatives, read once
  Arena arena_;
  Parts p_;
  Rng noise_;  // "train.policy_noise": a~'s eps and the dual critic's interpolation
};

}  // namespace csro::learners
