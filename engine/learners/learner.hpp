// A meta-learner: what `csro run` trains and meta-tests, as Env is what it acts on. Learners are
// templates over compile-time sizes (Dims); each lives in its own folder under engine/learners/
// and is registered by one line in engine/learners/registry.hpp.
//
// A learner owns its nets, its arena, its RNG streams, and:
//   static check_config(cfg, file)   the run-time sizes fit this instantiation (throws csro::Error)
//   static arena_bytes(cfg)          its arena's size: a dry run of its allocations
//   (Arena::measure),
//                                    pinned per env by tests/engine/learners/test_arena_budget.cpp
//   Learner(cfg, seed)               nets initialised from the "train.init" stream
//   step(pool, train) -> Stats       one gradient step on a meta-batch; no heap allocation
//   Stats::values()                  the step's numbers in the order of kColumns (progress.csv)
//   save_state(put) / load_state(get, source)   every learned number and RNG position, by section
//   prior_z, infer_z, act            the agent at meta-test time (eval/protocols.hpp)
//   arena()                          its budget, for the arena-budget test
// and, for a learner trained in stages before its steps (CORRO), kStages (their names) with
//   stage_updates(s, train), begin_stage(s), stage_step(s, pool, train) -> StageRow (an update's
//   numbers in the order of kStageColumns, loss first, NaN where the stage has none),
//   stage_probe(pool, train) -> ProbeRow (kProbeColumns, measured between updates),
//   end_stage(s, final row)          run by the pipeline, checkpointed after each stage
#pragma once

#include <algorithm>
#include <array>
#include <cmath>
#include <concepts>
#include <cstdint>
#include <cstring>
#include <initializer_list>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "engine/config/schema.hpp"
#include "engine/core/bytes.hpp"
#include "engine/core/error.hpp"
#include "engine/core/rng.hpp"
#include "engine/core/thread_pool.hpp"
#include "engine/data/dataset.hpp"
#include "engine/memory/arena.hpp"

namespace csro::learners {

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

template <class L>
concept MetaLearner = requires(L& l, const L& cl, ThreadPool& pool,
                               std::span<const TaskBuffer* const> train, Rng& rng, float* out,
                               const float* in, const config::Config& cfg) {
  typename L::Dims;
  { L::kColumns.size() } -> std::convertible_to<std::size_t>;
  { l.step(pool, train).values() } -> std::same_as<std::array<float, L::kColumns.size()>>;
  L::check_config(cfg, std::string());
  { L::arena_bytes(cfg) } -> std::same_as<std::size_t>;
  cl.prior_z(rng, out);
  l.infer_z(pool, in, 0, rng, out);
  l.act(pool, in, in, true, rng, out);
  { cl.arena() } -> std::same_as<const Arena&>;
};

// Throws unless the config's run-time sizes fit D; the checks every learner shares.
// context_layout: whether algo.use_next_obs_in_context must match D's rows (a learner whose rows
// always hold s' passes false).
template <class D>
void check_sizes(const config::Config& cfg, const std::string& file, bool context_layout = true) {
  auto fail = [&](const char* key, const std::string& expected, long long found) {
    throw Error({.file = file, .key = key, .expected = expected, .found = std::to_string(found)});
  };
  const auto& a = cfg.algo;
  if (a.latent_size != D::L)
    fail("algo.latent_size", std::to_string(D::L) + " (compiled)", a.latent_size);
  if (a.net_size != D::H) fail("algo.net_size", std::to_string(D::H) + " (compiled)", a.net_size);
  if (a.encoder_size != D::EH)
    fail("algo.encoder_size", std::to_string(D::EH) + " (compiled)", a.encoder_size);
  if (context_layout && a.use_next_obs_in_context != D::kNextObs)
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

// The "train.init" stream is drawn in one fixed order over every net a learner here may have:
// context encoder, CLUB net, policy, Q1, Q2, V, Gaussian context encoder, dual critic. A learner
// skips the draws of the nets it does not have (Mlp::skip_init), so each net starts from the same
// numbers whichever learner trains it, and as in every earlier version of the engine. (A new
// learner's own nets come after these.)

// The step's progress.csv columns shared by the learners of the paper (rlkit's names).
inline constexpr std::array<std::string_view, 12> kRlkitColumns = {
    "QF Loss",      "VF Loss",        "Policy Loss",         "Club Model Loss",
    "Club Loss",    "Z Loss",         "Q Predictions Mean",  "V Predictions Mean",
    "Log Pis Mean", "Policy mu Mean", "Policy log std Mean", "Z abs Mean"};

// Every RNG stream's position as one checkpoint section ("rng"), in the given order.
inline std::vector<std::byte> save_streams(std::initializer_list<const Rng*> streams) {
  ByteWriter w;
  for (const Rng* g : streams) append_rng_state(w, g->state());
  return std::move(w).release();
}
inline void load_streams(std::span<const std::byte> bytes, std::initializer_list<Rng*> streams,
                         const std::string& source) {
  const std::size_t n = streams.size() * kRngStateBytes;
  if (bytes.size() != n)
    throw Error({.file = source,
                 .key = "rng",
                 .expected = std::to_string(n) + " bytes",
                 .found = std::to_string(bytes.size()) + " bytes"});
  ByteReader r(bytes, source, "rng");
  for (Rng* g : streams) *g = Rng(read_rng_state(r));
  r.finish();
}

// z_t = mean_j e_tj over T tasks of N rows of width L, summed in j order then scaled by 1/N
// (reference: torch.mean).
inline void task_means(const float* e, int T, int N, int L, float* out) noexcept {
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

// mean |z| over T x L, the "Z abs Mean" column
inline float mean_abs(const float* z, int n) noexcept {
  double s = 0;
  for (int i = 0; i < n; ++i) s += std::abs(z[i]);
  return static_cast<float>(s / n);
}

}  // namespace csro::learners
