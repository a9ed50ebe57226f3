// CORRO (algo.name = "corro", ../shared/spec/baselines.md section 4) on the CSRO backbone (4.7),
// in its own three stages:
//
//   1. "cvae"     the CVAE on the pooled training-task transitions (cvae.hpp)
//   2. "infonce"  the transition encoder by InfoNCE against CVAE-prior (or reward-randomised)
//                 negatives that share the query's (s, a) (transition_encoder.hpp)
//   3. step()     BRAC on z = aggregate(frozen e_j): self-attention (its L + 1 parameters trained
//                 by the Q loss only) or the mean; sg(z) everywhere else; no encoder loss
//
// Choices where the paper is silent (baselines.md 6.4), written here and as [corro] keys:
// staged training (CORRO's own); L = CSRO's latent size, so the BRAC nets are CSRO's; CORRO's
// 2-layer encoder with one compiled width for every env (the largest of CORRO's configs, 4.6);
// the context is N = embedding_batch_size i.i.d. rows, as for CSRO, always [s, a, r, s'] (the
// negatives differ in s'); the stage-1 pool is the training tasks only (the release's quirk of
// training on the test tasks too is not reproduced, 4.2); the prior z (no context) is 0. The
// CVAE's batches are drawn with replacement, where the release's DataLoader shuffles each epoch
// (the same number of updates). Otherwise stages 1-2 are the release's (PKU-RL/CORRO c270fe8,
// train_generative_model.py, train_contrastive.py): prior u ~ N(0, I), M negatives on the
// query's (s, a), no input normalisation, tau = 0.1, F.normalize, one encoder for all rows.
//
// The pipeline runs the stages before the first step (pipeline/meta_run.hpp), checkpointing after
// each, so a killed run resumes at the start of the stage it was in with the same bytes: each
// stage draws from its own stream, keyed by (seed, stage), from its start.
#pragma once

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <limits>
#include <span>
#include <string>
#include <string_view>

#include "engine/config/schema.hpp"
#include "engine/core/bytes.hpp"
#include "engine/core/error.hpp"
#include "engine/core/rng.hpp"
#include "engine/core/thread_pool.hpp"
#include "engine/data/dataset.hpp"
#include "engine/learners/actor_critic.hpp"
#include "engine/learners/context_encoder.hpp"
#include "engine/learners/corro/corro_losses.hpp"
#include "engine/learners/corro/corro_probe.hpp"
#include "engine/learners/corro/cvae.hpp"
#include "engine/learners/corro/transition_encoder.hpp"
#include "engine/learners/csro/club.hpp"
#include "engine/learners/learner.hpp"
#include "engine/learners/meta_batch.hpp"
#include "engine/memory/arena.hpp"

namespace csro::learners {

// The compiled widths, checked against [corro] (config keys say what a run used).
struct CorroWidths {
  static constexpr int kEncoderHidden = 128, kCvaeHidden = 128, kCvaeLatent = 64;
  static constexpr int kMaxCvaeBatch = 1024, kMaxNceBatch = 128, kMaxNegatives = 32;
  static constexpr int kProbeBatch = 64;  // queries per probe of stages.csv
};

template <class D_>
class CorroLearner {
 public:
  // CSRO's sizes with s' always in the context rows
  using Dims = learners::Dims<D_::S, D_::A, D_::L, true, D_::kMaxTasks, D_::kMaxContext,
                              D_::kMaxBatch, D_::H, D_::EH>;
  using D = Dims;
  using W = CorroWidths;
  static constexpr int S = D::S, A = D::A, L = D::L, C = D::C;
  static_assert(C == 2 * S + A + 1);
  static constexpr std::array<std::string_view, 14> kColumns = {"QF Loss",
                                                                "VF Loss",
                                                                "Policy Loss",
                                                                "CVAE Loss",
                                                                "CVAE KL",
                                                                "CVAE Next Obs MSE",
                                                                "CVAE Reward MSE",
                                                                "NCE Loss",
                                                                "Q Predictions Mean",
                                                                "V Predictions Mean",
                                                                "Log Pis Mean",
                                                                "Policy mu Mean",
                                                                "Policy log std Mean",
                                                                "Z abs Mean"};
  static constexpr std::array<std::string_view, 2> kStages = {"cvae", "infonce"};
  // stages.csv: an update's numbers (averaged over a window; NaN where the stage has none: the
  // CVAE's terms in stage 2), then a probe's (stage_probe, on the rows meta_run.hpp says): the
  // negatives' distance from their query and spread over u, the CVAE posterior's active dims,
  // and the mean cosine of a query's embedding with its key's, its negatives' and the next query's
  static constexpr std::array<std::string_view, 4> kStageColumns = {"loss", "kl", "mse_next_obs",
                                                                    "mse_reward"};
  static constexpr std::array<std::string_view, 8> kProbeColumns = {
      "neg_reward_gap", "neg_next_obs_gap", "u_reward_sd",        "u_next_obs_sd",
      "active_dims",    "cos_query_key",    "cos_query_negative", "cos_query_query"};
  using StageRow = std::array<float, kStageColumns.size()>;
  using ProbeRow = std::array<float, kProbeColumns.size()>;

  struct Stats {
    RlkitStats rl;
    StageRow cvae{};  // stage 1's final window: L_CVAE, KL, MSE s', MSE r
    float nce_loss = 0;
    std::array<float, kColumns.size()> values() const noexcept {
      return {rl.qf_loss,     rl.vf_loss,     rl.policy_loss,    cvae[0],      cvae[1],
              cvae[2],        cvae[3],        nce_loss,          rl.q_mean,    rl.v_mean,
              rl.log_pi_mean, rl.policy_mean, rl.policy_log_std, rl.z_mean_abs};
    }
  };

  static void check_config(const config::Config& cfg, const std::string& file) {
    check_sizes<D>(cfg, file, /*context_layout=*/false);  // CORRO's rows always hold s'
    const auto& c = cfg.corro;
    auto compiled = [&](const char* key, int value, int compiled_value) {
      if (value != compiled_value)
        throw Error({.file = file,
                     .key = key,
                     .expected = std::to_string(compiled_value) + " (compiled)",
                     .found = std::to_string(value)});
    };
    compiled("corro.encoder_hidden", c.encoder_hidden, W::kEncoderHidden);
    compiled("corro.cvae_hidden", c.cvae_hidden, W::kCvaeHidden);
    compiled("corro.cvae_latent", c.cvae_latent, W::kCvaeLatent);
    auto at_most = [&](const char* key, int value, int most) {
      if (value > most)
        throw Error({.file = file,
                     .key = key,
                     .expected = "at most " + std::to_string(most) + " (compiled)",
                     .found = std::to_string(value)});
    };
    at_most("corro.cvae_batch", c.cvae_batch, W::kMaxCvaeBatch);
    at_most("corro.nce_batch", c.nce_batch, W::kMaxNceBatch);
    at_most("corro.nce_negatives", c.nce_negatives, W::kMaxNegatives);
  }

  static std::size_t arena_bytes(const config::Config& c) {
    return Arena::measure("learner.corro", [&](Arena& a) { Parts p(a, c, 0); });
  }

  CorroLearner(const config::Config& cfg, std::uint64_t seed)
      : algo_(cfg.algo),
        corro_(cfg.corro),
        seed_(seed),
        self_attention_(cfg.corro.aggregator == "selfattn"),
        generative_(cfg.corro.negatives == "generative"),
        arena_("learner.corro", arena_bytes(cfg)),
        p_(arena_, cfg, seed),
        noise_(seed, "train.policy_noise", 0),
        stage_rng_(seed, "corro.stage", 0),
        probe_rng_(seed, "corro.probe", 0) {
    Rng init(seed, "train.init", 0);  // in the order of learner.hpp, then CORRO's own nets
    MeanEncoder<D>::Net::skip_init(init);
    Club<D>::Net::skip_init(init);
    p_.ac.sac.init(init);
    GaussianProduct<D>::Net::skip_init(init);
    p_.ac.init_brac(init);
    p_.cvae.encoder().init(init);
    p_.cvae.decoder().init(init);
    p_.encoder.net().init(init);
    // PyTorch's default Linear init, U(+-1/sqrt(fan_in)) for w and b (4.1)
    p_.aggregator.init(init, static_cast<float>(1.0 / std::sqrt(static_cast<double>(L))));
  }

  // ---- stages 1 and 2 ----------------------------------------------------------------------
  std::int64_t stage_updates(int stage, std::span<const TaskBuffer* const> train) const {
    if (stage == 0) {  // cvae_epochs passes over the pool, cvae_batch rows per update
      std::size_t pool = 0;
      for (const TaskBuffer* b : train) pool += b->size();
      return static_cast<std::int64_t>(
          std::ceil(corro_.cvae_epochs * static_cast<double>(pool) / corro_.cvae_batch));
    }
    return corro_.nce_updates >= 0
               ? corro_.nce_updates
               : static_cast<std::int64_t>(algo_.num_iterations) * algo_.num_train_steps_per_itr;
  }
  void begin_stage(int stage) {
    stage_rng_ = Rng(seed_, stage == 0 ? "corro.cvae" : "corro.infonce", 0);
    probe_rng_ = Rng(seed_, "corro.probe", static_cast<std::uint64_t>(stage));
  }
  // One update of the stage; returns its loss (and stage 1's terms).
  StageRow stage_step(int stage, ThreadPool& pool,
                      std::span<const TaskBuffer* const> train) noexcept {
    if (stage == 0) {
      const CvaeLosses c = cvae_step(pool, train);
      return {c.loss, c.kl, c.mse_next_obs, c.mse_reward};
    }
    const float nan = std::numeric_limits<float>::quiet_NaN();
    return {nce_step(pool, train), nan, nan, nan};
  }
  // the stage's final window (the mean of its last updates), for the progress columns
  void end_stage(int stage, const StageRow& last) noexcept {
    if (stage == 0)
      cvae_last_ = last;
    else
      nce_loss_ = last[0];
  }

  // The probe between two updates of either stage, on fresh draws of its own stream (the
  // training's draws and bytes are those of a run without it): kProbeBatch (query, key) pairs
  // and nce_negatives negatives per query as stage 2 makes them, the CVAE posterior of the
  // queries and the transition encoder's embeddings of all of them.
  ProbeRow stage_probe(ThreadPool& pool, std::span<const TaskBuffer* const> train) noexcept {
    const int m = corro_.nce_negatives;
    const int b = std::min(W::kProbeBatch, EncoderT::kMaxRows / (2 + m));
    nce_rows(pool, train, b, m, probe_rng_);
    const float* queries = p_.rows;
    const float* negatives = p_.rows + static_cast<std::ptrdiff_t>(2 * b) * C;
    const corro_probe::NegativeGaps gaps =
        corro_probe::negative_gaps(b, m, S, A, queries, negatives);
    const int active =
        corro_probe::active_dims(b, W::kCvaeLatent, p_.cvae.posterior(pool, queries, b));
    const float* e = p_.encoder.encode(pool, p_.rows, b * (2 + m));
    const float* k = e + static_cast<std::ptrdiff_t>(b) * L;
    const float* n = e + static_cast<std::ptrdiff_t>(2 * b) * L;
    return {static_cast<float>(gaps.reward_gap),
            static_cast<float>(gaps.next_obs_gap),
            static_cast<float>(gaps.reward_sd),
            static_cast<float>(gaps.next_obs_sd),
            static_cast<float>(active),
            static_cast<float>(corro_probe::mean_cosine(b, 1, L, e, k)),
            static_cast<float>(corro_probe::mean_cosine(b, m, L, e, n)),
            static_cast<float>(corro_probe::mean_cosine(b - 1, 1, L, e, e + L))};
  }

  // ---- stage 3: one BRAC step on the frozen encoder ------------------------------------------
  Stats step(ThreadPool& pool, std::span<const TaskBuffer* const> train) noexcept {
    const int T = algo_.meta_batch, N = algo_.embedding_batch_size, B = algo_.batch_size;
    const int rl_rows = T * B;
    Stats st;
    MetaBatch<D>& batch = p_.batch;
    batch.sample_step(train, T, N, B);
    const float* e = p_.encoder.encode(pool, batch.context(), T * N);
    aggregate(e, T, N, p_.z);
    p_.ac.prepare(
        pool, T, B, batch.rl(), p_.z, noise_,
        [&](const rl::RlBatch& to) { batch.sample_rl(train, T, B, to); }, [&] { return p_.z; },
        st.rl);
    // 10. Q update; with self-attention z's gradient from the Q nets trains the aggregator only
    st.rl.qf_loss = p_.ac.sac.update_q(pool, rl_rows, self_attention_);
    if (self_attention_) train_aggregator(pool, e, T, N, B);
    p_.ac.finish(pool, rl_rows, st.rl);
    st.rl.z_mean_abs = mean_abs(p_.z, T * L);
    st.cvae = cvae_last_;
    st.nce_loss = nce_loss_;
    return st;
  }

  // ---- the agent at meta-test time ---------------------------------------------------------
  void prior_z(Rng&, float* z) const noexcept { std::fill(z, z + L, 0.0f); }
  void infer_z(ThreadPool& pool, const float* context, int rows, Rng& rng, float* z) noexcept {
    if (rows <= 0) return prior_z(rng, z);
    rows = std::min(rows, D::kMaxEvalContext);
    aggregate(p_.encoder.encode(pool, context, rows), 1, rows, z);
  }
  void act(ThreadPool& pool, const float* obs, const float* z, bool deterministic, Rng& rng,
           float* action) noexcept {
    p_.ac.sac.act(pool, obs, z, deterministic, rng, action);
  }

  // ---- checkpoints -------------------------------------------------------------------------
  template <class Put>
  void save_state(Put&& put) const {
    Sac::put_net(put, "cvae.encoder", p_.cvae.encoder());
    Sac::put_net(put, "cvae.decoder", p_.cvae.decoder());
    Sac::put_net(put, "transition_encoder", p_.encoder.net());
    Sac::put_net(put, "aggregator", p_.aggregator);
    p_.ac.save_state(put);
    ByteWriter losses;
    for (float v : cvae_last_) losses.put<float>(v);
    losses.put<float>(nce_loss_);
    put("corro.stage_losses", std::move(losses).release());
    put("rng", p_.batch.streams_section(noise_));
  }
  template <class Get>
  void load_state(Get&& get, const std::string& source) {
    Sac::get_net(get, "cvae.encoder", p_.cvae.encoder(), source);
    Sac::get_net(get, "cvae.decoder", p_.cvae.decoder(), source);
    Sac::get_net(get, "transition_encoder", p_.encoder.net(), source);
    Sac::get_net(get, "aggregator", p_.aggregator, source);
    p_.ac.load_state(get, source);
    ByteReader losses(get("corro.stage_losses"), source, "corro.stage_losses");
    for (float& v : cvae_last_) v = losses.get<float>();
    nce_loss_ = losses.get<float>();
    losses.finish();
    p_.batch.load_streams_section(get("rng"), noise_, source);
  }

  const Arena& arena() const noexcept { return arena_; }
  const float* last_z() const noexcept { return p_.z; }

 private:
  using Sac = typename ActorCritic<D>::Sac;
  using CvaeT = Cvae<S, A, W::kCvaeHidden, W::kCvaeLatent,
                     std::max(W::kMaxCvaeBatch, W::kMaxNceBatch* W::kMaxNegatives)>;
  static constexpr int kMaxNceRows = W::kMaxNceBatch * (2 + W::kMaxNegatives);
  using EncoderT = TransitionEncoder<C, W::kEncoderHidden, L, kMaxNceRows,
                                     std::max(D::kMaxCtxRows, D::kMaxEvalContext)>;
  using Aggregator = nn::Mlp<kernels::Act::identity, L, 1>;  // score_j = w . e_j + b

  struct Parts {
    Parts(Arena& a, const config::Config& c, std::uint64_t seed)
        : batch(a, seed),
          ac(a, c.algo),
          cvae(a, Sac::adam(c.corro.cvae_lr)),
          encoder(a, Sac::adam(c.corro.encoder_lr)),
          aggregator(a, "aggregator", Sac::adam(c.corro.aggregator_lr)) {
      auto f = [&](std::size_t n, const char* what) { return a.alloc_zeroed<float>(n, what); };
      z = f(std::size_t{D::kMaxTasks} * L, "z");
      weights = f(std::max<std::size_t>(D::kMaxCtxRows, D::kMaxEvalContext), "attention.weights");
      grad_z = f(std::size_t{D::kMaxTasks} * L, "grad_z");
      grad_w = f(L, "attention.grad_w");
      rows = f(std::size_t{kMaxNceRows} * C, "corro.rows");
      sa = f(std::size_t{W::kMaxNceBatch} * W::kMaxNegatives * (S + A), "corro.negative_sa");
      draw = rl::RlBatch::allocate(a, 2, S, A, "corro.draw");
      draw_rows = a.alloc_zeroed<std::uint32_t>(2, "corro.draw_rows");
    }
    MetaBatch<D> batch;
    ActorCritic<D> ac;
    CvaeT cvae;
    EncoderT encoder;
    Aggregator aggregator;
    float *z, *weights, *grad_z, *grad_w, *rows, *sa;
    rl::RlBatch draw;  // one or two transitions of one task, before they become rows
    std::uint32_t* draw_rows;
  };

  // n transitions of task `task` as [s, a, r, s'] rows at `out` (n <= 2)
  void draw_rows(const TaskBuffer& task, int n, Rng& rng, float* out) noexcept {
    const rl::RlBatch& d = p_.draw;
    task.sample(rng, static_cast<std::size_t>(n),
                BatchOut{d.obs, d.act, d.rew, d.next_obs, d.done, p_.draw_rows});
    for (int i = 0; i < n; ++i) {
      float* row = out + static_cast<std::ptrdiff_t>(i) * C;
      std::memcpy(row, d.obs + i * S, sizeof(float) * S);
      std::memcpy(row + S, d.act + i * A, sizeof(float) * A);
      row[S + A] = d.rew[i];
      std::memcpy(row + S + A + 1, d.next_obs + i * S, sizeof(float) * S);
    }
  }
  static int draw_task(std::size_t n_train, Rng& rng) noexcept {
    return static_cast<int>(rng.below(static_cast<std::uint32_t>(n_train)));
  }

  // stage 1: cvae_batch transitions of the pool (a task uniformly, then a transition of it;
  // the tasks' datasets are the same size, so this is uniform over the pool)
  CvaeLosses cvae_step(ThreadPool& pool, std::span<const TaskBuffer* const> train) noexcept {
    const int n = corro_.cvae_batch;
    for (int r = 0; r < n; ++r)
      draw_rows(*train[static_cast<std::size_t>(draw_task(train.size(), stage_rng_))], 1,
                stage_rng_, p_.rows + static_cast<std::ptrdiff_t>(r) * C);
    return p_.cvae.update(pool, p_.rows, n, static_cast<float>(corro_.cvae_beta), stage_rng_);
  }

  // stage 2: one InfoNCE update on the rows of nce_rows
  float nce_step(ThreadPool& pool, std::span<const TaskBuffer* const> train) noexcept {
    const int b = corro_.nce_batch, m = corro_.nce_negatives;
    nce_rows(pool, train, b, m, stage_rng_);
    return p_.encoder.update(pool, p_.rows, b, m, static_cast<float>(corro_.nce_temperature));
  }

  // b (query, key) pairs of one task each, then m negatives per query sharing its (s, a), into
  // p_.rows (queries, keys, negatives); every draw from rng
  void nce_rows(ThreadPool& pool, std::span<const TaskBuffer* const> train, int b, int m,
                Rng& rng) noexcept {
    float* queries = p_.rows;
    float* keys = p_.rows + static_cast<std::ptrdiff_t>(b) * C;
    float* negatives = p_.rows + static_cast<std::ptrdiff_t>(2 * b) * C;
    for (int i = 0; i < b; ++i) {
      float pair[2 * C];
      draw_rows(*train[static_cast<std::size_t>(draw_task(train.size(), rng))], 2, rng, pair);
      std::memcpy(queries + static_cast<std::ptrdiff_t>(i) * C, pair, sizeof(float) * C);
      std::memcpy(keys + static_cast<std::ptrdiff_t>(i) * C, pair + C, sizeof(float) * C);
    }
    // every negative starts as its query; then (r, s') are replaced
    for (int i = 0; i < b; ++i)
      for (int k = 0; k < m; ++k) {
        const std::ptrdiff_t j = static_cast<std::ptrdiff_t>(i) * m + k;
        std::memcpy(negatives + j * C, queries + static_cast<std::ptrdiff_t>(i) * C,
                    sizeof(float) * C);
        std::memcpy(p_.sa + j * (S + A), queries + static_cast<std::ptrdiff_t>(i) * C,
                    sizeof(float) * (S + A));
      }
    if (generative_) {
      const float* gen = p_.cvae.generate(pool, p_.sa, b * m, rng);  // (s'~, r~) rows
      for (int j = 0; j < b * m; ++j) {
        float* row = negatives + static_cast<std::ptrdiff_t>(j) * C;
        row[S + A] = gen[static_cast<std::ptrdiff_t>(j) * (S + 1) + S];
        std::memcpy(row + S + A + 1, gen + static_cast<std::ptrdiff_t>(j) * (S + 1),
                    sizeof(float) * S);
      }
    } else {  // reward_randomize: r + N(0, sigma_r^2), s' kept
      const float sigma = static_cast<float>(corro_.reward_std);
      for (int j = 0; j < b * m; ++j)
        negatives[static_cast<std::ptrdiff_t>(j) * C + S + A] += sigma * rng.normal();
    }
  }

  // z_t from task t's n embeddings: self-attention or the mean
  void aggregate(const float* e, int tasks, int n, float* z) noexcept {
    if (!self_attention_) return task_means(e, tasks, n, L, z);
    const auto layer = std::as_const(p_.aggregator).template layer<0>();
    losses::attention_aggregate(tasks, n, L, e, layer.w, layer.b[0], p_.weights, z);
  }

  // dL_Q/dz_t = sum over task t's rows of the Q nets' input gradients in the z columns, through
  // the softmax into (w, b); one Adam step on them
  void train_aggregator(ThreadPool& pool, const float* e, int T, int N, int B) noexcept {
    for (int t = 0; t < T; ++t)
      for (int d = 0; d < L; ++d)
        p_.grad_z[t * L + d] = static_cast<float>(p_.ac.sac.z_gradient(t, d, B));
    auto layer = p_.aggregator.template layer<0>();
    layer.db[0] =
        losses::attention_aggregate_backward(T, N, L, e, p_.weights, p_.grad_z, p_.grad_w);
    std::copy(p_.grad_w, p_.grad_w + L, layer.dw);
    p_.aggregator.adam_step(pool);
  }

  config::AlgoConfig algo_;
  config::CorroConfig corro_;
  std::uint64_t seed_;
  bool self_attention_, generative_;  // corro.aggregator, corro.negatives (read once)
  Arena arena_;
  Parts p_;
  Rng noise_;      // "train.policy_noise": a~'s eps and the dual critic's interpolation
  Rng stage_rng_;  // stages 1-2: their draws and noise, from each stage's start
  Rng probe_rng_;  // stage_probe's draws, from each stage's start
  StageRow cvae_last_{};
  float nce_loss_ = 0;
};

}  // namespace csro::learners
