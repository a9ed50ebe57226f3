// The rows an actor-critic step works on: an RL batch of T tasks x B transitions, and the nets'
// input rows built from it with each task's z repeated over its B rows (spec 4 steps 2-3).
//
//   [s, z]       policy and V          [s', z]      target V
//   [s, a_b, z]  Q on the data action  [s, a~, z]   Q and the dual critic on the policy's action
#pragma once

#include <cstddef>
#include <cstring>

#include "engine/memory/arena.hpp"

namespace csro::rl {

// One RL batch, rows task-major (task t's B rows are rows t*B .. t*B+B-1).
struct RlBatch {
  float *obs = nullptr, *act = nullptr, *rew = nullptr, *next_obs = nullptr, *done = nullptr;

  static RlBatch allocate(Arena& arena, std::size_t rows, int S, int A, const char* name) {
    const std::string p(name);
    return {arena.alloc_zeroed<float>(rows * S, p + ".obs"),
            arena.alloc_zeroed<float>(rows * A, p + ".act"),
            arena.alloc_zeroed<float>(rows, p + ".rew"),
            arena.alloc_zeroed<float>(rows * S, p + ".next_obs"),
            arena.alloc_zeroed<float>(rows, p + ".done")};
  }
};

// The input rows of an RL batch for state width S, action width A and latent width L.
template <int S, int A, int L>
struct NetInputs {
  static constexpr int kSz = S + L, kSaz = S + A + L;
  float *sz = nullptr, *next_z = nullptr, *saz = nullptr, *sanz = nullptr;

  // next_z only when the target V reads it (not for the dual critic's extra batches)
  static NetInputs allocate(Arena& arena, std::size_t rows, bool with_next, const char* name) {
    const std::string p(name);
    NetInputs x;
    x.sz = arena.alloc_zeroed<float>(rows * kSz, p + ".sz");
    if (with_next) x.next_z = arena.alloc_zeroed<float>(rows * kSz, p + ".next_z");
    x.saz = arena.alloc_zeroed<float>(rows * kSaz, p + ".saz");
    x.sanz = arena.alloc_zeroed<float>(rows * kSaz, p + ".sanz");
    return x;
  }

  // z_all: T x L. Writes [s, z], [s', z] (when next_z is set), [s, a_b, z], and a copy of the
  // latter into sanz, whose action columns set_policy_actions overwrites with a~.
  void build(int T, int B, const RlBatch& from, const float* z_all) const noexcept {
    for (int t = 0; t < T; ++t) {
      const float* z = z_all + t * L;
      for (int b = 0; b < B; ++b) {
        const std::ptrdiff_t k = static_cast<std::ptrdiff_t>(t) * B + b;
        float* row_sz = sz + k * kSz;
        std::memcpy(row_sz, from.obs + k * S, sizeof(float) * S);
        std::memcpy(row_sz + S, z, sizeof(float) * L);
        if (next_z) {
          float* nz = next_z + k * kSz;
          std::memcpy(nz, from.next_obs + k * S, sizeof(float) * S);
          std::memcpy(nz + S, z, sizeof(float) * L);
        }
        float* row_saz = saz + k * kSaz;
        std::memcpy(row_saz, from.obs + k * S, sizeof(float) * S);
        std::memcpy(row_saz + S, from.act + k * A, sizeof(float) * A);
        std::memcpy(row_saz + S + A, z, sizeof(float) * L);
        std::memcpy(sanz + k * kSaz, row_saz, sizeof(float) * kSaz);
      }
    }
  }

  // [s, a~, z]: the policy's actions (rows x A) into sanz's action columns
  void set_policy_actions(int rows, const float* a_new) const noexcept {
    for (int k = 0; k < rows; ++k)
      std::memcpy(sanz + static_cast<std::ptrdiff_t>(k) * kSaz + S, a_new + k * A,
                  sizeof(float) * A);
  }
};

}  // namespace csro::rl
