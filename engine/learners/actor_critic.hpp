// The actor-critic half of a meta-learner's step (spec 4 steps 3-7 and 10-14), shared by every
// learner whose agent is the context-conditioned SAC (rl/sac_backbone.hpp) with BRAC on
// locomotion (rl/brac.hpp, algo.use_brac). A learner's step is then
//
//   z from its encoder -> prepare() -> its encoder terms -> sac.update_q() -> its encoder step
//   -> finish()
//
// With use_brac = false (the point robot) there is no dual critic, no divergence and no alpha
// update (alpha has no effect there; the reference still trains them, spec 9.2), and no memory
// for them either.
#pragma once

#include <array>
#include <optional>
#include <string>

#include "engine/config/schema.hpp"
#include "engine/core/rng.hpp"
#include "engine/core/thread_pool.hpp"
#include "engine/learners/learner.hpp"
#include "engine/memory/arena.hpp"
#include "engine/rl/brac.hpp"
#include "engine/rl/rl_batch.hpp"
#include "engine/rl/sac_backbone.hpp"

namespace csro::learners {

// One step's numbers: kRlkitColumns in order, then BRAC's (0 with use_brac = false).
struct RlkitStats {
  float qf_loss = 0, vf_loss = 0, policy_loss = 0;
  float vd_loss = 0, club_loss = 0, z_loss = 0;
  float q_mean = 0, v_mean = 0, log_pi_mean = 0, policy_mean = 0, policy_log_std = 0;
  float z_mean_abs = 0;
  float dual_critic_loss = 0, divergence = 0, alpha = 0;

  std::array<float, kRlkitColumns.size()> values() const noexcept {
    return {qf_loss, vf_loss, policy_loss, vd_loss,     club_loss,      z_loss,
            q_mean,  v_mean,  log_pi_mean, policy_mean, policy_log_std, z_mean_abs};
  }
};

template <class D>
class ActorCritic {
 public:
  using Sac = rl::SacBackbone<D::S, D::A, D::L, D::H, D::kMaxRlRows>;
  using Brac = rl::Brac<D::S, D::A, D::L, D::H, D::kMaxRlRows>;

  ActorCritic(Arena& arena, const config::AlgoConfig& cfg) : sac(arena, cfg) {
    if (cfg.use_brac) brac_.emplace(arena, cfg);
  }

  // the dual critic's place in the init stream is last (learner.hpp)
  void init_brac(Rng& init) {
    if (brac_) brac_->init(init);
  }

  // Steps 3-7 on the step's RL batch with its z (T x L): inputs, a~ ~ pi(s, z), Q and V on the
  // data, BRAC's dual critic and divergence, and the Q targets from the target V.
  // sample_extra(RlBatch&) and extra_z() serve BRAC's extra batches (rl::Brac::train_critic).
  template <class SampleExtra, class ExtraZ>
  void prepare(ThreadPool& pool, int T, int B, const rl::RlBatch& batch, const float* z, Rng& noise,
               SampleExtra&& sample_extra, ExtraZ&& extra_z, RlkitStats& st) noexcept {
    const int rows = T * B;
    sac.inputs().build(T, B, batch, z);
    sac.sample_actions(pool, rows, noise);
    sac.critics_forward(pool, rows);
    if (brac_) {
      const auto c = brac_->train_critic(pool, sac, T, B, sample_extra, extra_z, noise);
      st.dual_critic_loss = c.loss;
      st.divergence = c.divergence;
    }
    sac.q_targets(rows, batch);
  }

  // Steps 11-14: V and its target, the policy (with BRAC's divergence term), alpha, and the
  // step's means.
  void finish(ThreadPool& pool, int rows, RlkitStats& st) noexcept {
    st.vf_loss = sac.update_v(pool, rows);
    st.policy_loss = sac.policy_gradient(pool, rows);
    if (brac_)
      st.policy_loss +=
          brac_->add_to_policy_gradient(pool, rows, st.divergence, sac.policy_action_gradient());
    sac.update_policy(pool, rows);
    if (brac_) brac_->update_alpha(st.divergence);
    st.alpha = brac_ ? brac_->alpha() : 0.0f;
    const auto s = sac.summarize(rows);
    st.q_mean = s.q_mean;
    st.v_mean = s.v_mean;
    st.log_pi_mean = s.log_pi_mean;
    st.policy_mean = s.policy_mean;
    st.policy_log_std = s.policy_log_std;
  }

  // checkpoint sections: the backbone's, then BRAC's only with use_brac (so point-robot files
  // hold no dual critic)
  template <class Put>
  void save_state(Put&& put) const {
    sac.save_state(put);
    if (brac_) brac_->save_state(put);
  }
  template <class Get>
  void load_state(Get&& get, const std::string& source) {
    sac.load_state(get, source);
    if (brac_) brac_->load_state(get, source);
  }

  Sac sac;

 private:
  std::optional<Brac> brac_;  // with algo.use_brac only
};

}  // namespace csro::learners
