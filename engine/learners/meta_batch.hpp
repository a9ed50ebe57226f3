// The data of one meta-training step (spec 4 steps 1-2): T training tasks drawn without
// replacement, then per task a context batch of N transitions and RL batches of B transitions,
// each drawn from that task's offline dataset. Two RNG streams: "train.meta_batch" for the task
// draw, "train.sample" for the transitions (the learner owns a third for its own noise).
#pragma once

#include <algorithm>
#include <array>
#include <cstdint>
#include <cstring>
#include <span>
#include <string>
#include <vector>

#include "engine/core/rng.hpp"
#include "engine/data/dataset.hpp"
#include "engine/learners/learner.hpp"
#include "engine/memory/arena.hpp"
#include "engine/rl/rl_batch.hpp"

namespace csro::learners {

// D: the learner's Dims (learner.hpp).
template <class D>
class MetaBatch {
 public:
  static constexpr int S = D::S, A = D::A, C = D::C;
  static constexpr int kMaxTrainTasks = 1024;
  static constexpr std::size_t kSampleRows = std::max(D::kMaxContext, D::kMaxBatch);

  MetaBatch(Arena& arena, std::uint64_t seed)
      : rng_tasks_(seed, "train.meta_batch", 0),
        rng_sample_(seed, "train.sample", 0),
        context_(arena.alloc_zeroed<float>(std::size_t{D::kMaxCtxRows} * C, "ctx")),
        context_sa_(arena.alloc_zeroed<float>(std::size_t{D::kMaxCtxRows} * D::kClubIn, "ctx_sa")),
        rl_(rl::RlBatch::allocate(arena, D::kMaxRlRows, S, A, "rl")),
        rows_(arena.alloc_zeroed<std::uint32_t>(kSampleRows, "s.rows")),
        drawn_(rl::RlBatch::allocate(arena, kSampleRows, S, A, "s")) {}

  // Steps 1-2 whole: T tasks, N context rows and B RL rows of each (into context() and rl()).
  void sample_step(std::span<const TaskBuffer* const> train, int T, int N, int B) noexcept {
    draw_tasks(static_cast<int>(train.size()), T);
    sample_context(train, T, N);
    sample_rl(train, T, B, rl_);
  }

  // Partial Fisher-Yates over the n_train training slots (mb_replace = false).
  void draw_tasks(int n_train, int T) noexcept {
    for (int i = 0; i < n_train; ++i) perm_[i] = i;
    for (int i = 0; i < T; ++i) {
      const int j = i + static_cast<int>(rng_tasks_.below(static_cast<std::uint32_t>(n_train - i)));
      std::swap(perm_[i], perm_[j]);
      tasks_[i] = perm_[i];
    }
  }
  // The drawn tasks' slots (T of them): the task identities of the max-MI term.
  const std::int32_t* tasks() const noexcept { return tasks_.data(); }

  // Context rows [s, a, r (, s')] and the CLUB input (s, a), task-major, N per drawn task.
  void sample_context(std::span<const TaskBuffer* const> train, int T, int N) noexcept {
    for (int t = 0; t < T; ++t) {
      draw(*train[static_cast<std::size_t>(tasks_[t])], N);
      for (int j = 0; j < N; ++j) {
        float* row = context_ + (static_cast<std::ptrdiff_t>(t) * N + j) * C;
        std::memcpy(row, drawn_.obs + j * S, sizeof(float) * S);
        std::memcpy(row + S, drawn_.act + j * A, sizeof(float) * A);
        row[S + A] = drawn_.rew[j];
        if constexpr (D::kNextObs)
          std::memcpy(row + S + A + 1, drawn_.next_obs + j * S, sizeof(float) * S);
        std::memcpy(context_sa_ + (static_cast<std::ptrdiff_t>(t) * N + j) * D::kClubIn, row,
                    sizeof(float) * D::kClubIn);
      }
    }
  }
  const float* context() const noexcept { return context_; }
  const float* context_sa() const noexcept { return context_sa_; }

  // B transitions of each drawn task into `to` (the step's batch, or BRAC's extra batches).
  void sample_rl(std::span<const TaskBuffer* const> train, int T, int B,
                 const rl::RlBatch& to) noexcept {
    for (int t = 0; t < T; ++t) {
      draw(*train[static_cast<std::size_t>(tasks_[t])], B);
      const std::ptrdiff_t k0 = static_cast<std::ptrdiff_t>(t) * B;
      std::memcpy(to.obs + k0 * S, drawn_.obs, sizeof(float) * B * S);
      std::memcpy(to.act + k0 * A, drawn_.act, sizeof(float) * B * A);
      std::memcpy(to.rew + k0, drawn_.rew, sizeof(float) * B);
      std::memcpy(to.next_obs + k0 * S, drawn_.next_obs, sizeof(float) * B * S);
      std::memcpy(to.done + k0, drawn_.done, sizeof(float) * B);
    }
  }
  // the step's own RL batch
  const rl::RlBatch& rl() const noexcept { return rl_; }

  // The checkpoint section "rng": this sampler's two streams, then the learner's noise stream.
  std::vector<std::byte> streams_section(const Rng& noise) const {
    return save_streams({&rng_tasks_, &rng_sample_, &noise});
  }
  void load_streams_section(std::span<const std::byte> bytes, Rng& noise,
                            const std::string& source) {
    load_streams(bytes, {&rng_tasks_, &rng_sample_, &noise}, source);
  }

 private:
  void draw(const TaskBuffer& buffer, int n) noexcept {
    buffer.sample(
        rng_sample_, static_cast<std::size_t>(n),
        BatchOut{drawn_.obs, drawn_.act, drawn_.rew, drawn_.next_obs, drawn_.done, rows_});
  }

  Rng rng_tasks_, rng_sample_;
  std::array<int, kMaxTrainTasks> perm_{};
  std::array<std::int32_t, D::kMaxTasks> tasks_{};
  float *context_, *context_sa_;
  rl::RlBatch rl_;
  std::uint32_t* rows_;
  rl::RlBatch drawn_;  // one task's draw, before it is placed
};

}  // namespace csro::learners
