// The SAC behaviour agent's replay buffer (pytorch_sac replay_buffer.py): a ring of fixed
// capacity, allocated once, sampled uniformly with replacement from what it holds. It stores the
// bootstrap mask not_done_no_max (1 at time-limit ends, spec 7.1), which is what the update uses.
#pragma once

#include <cstddef>
#include <cstdint>
#include <vector>

#include "engine/core/fatal.hpp"
#include "engine/core/rng.hpp"
#include "engine/rl/sac_behavior.hpp"

namespace csro::collect {

template <int S, int A>
class ReplayBuffer {
 public:
  explicit ReplayBuffer(std::size_t capacity)
      : capacity_(capacity),
        obs_(capacity * S),
        act_(capacity * A),
        reward_(capacity),
        next_obs_(capacity * S),
        not_done_(capacity) {
    CSRO_ASSERT(capacity > 0);
  }

  std::size_t size() const noexcept { return full_ ? capacity_ : next_; }
  std::size_t capacity() const noexcept { return capacity_; }

  void add(const float* obs, const float* act, float reward, const float* next_obs,
           float not_done_no_max) noexcept {
    const std::size_t i = next_;
    for (int k = 0; k < S; ++k) obs_[i * S + k] = obs[k];
    for (int k = 0; k < A; ++k) act_[i * A + k] = act[k];
    reward_[i] = reward;
    for (int k = 0; k < S; ++k) next_obs_[i * S + k] = next_obs[k];
    not_done_[i] = not_done_no_max;
    next_ = (next_ + 1) % capacity_;
    if (next_ == 0) full_ = true;
  }

  // batch.rows rows, row index = rng.below(size()) drawn in order; size() > 0.
  void sample(Rng& rng, const rl::SacBatch& batch) const noexcept {
    CSRO_ASSERT(size() > 0);
    const auto n = static_cast<std::uint32_t>(size());
    for (std::size_t r = 0; r < static_cast<std::size_t>(batch.rows); ++r) {
      const std::size_t i = rng.below(n);
      for (int k = 0; k < S; ++k) batch.obs[r * S + k] = obs_[i * S + k];
      for (int k = 0; k < A; ++k) batch.act[r * A + k] = act_[i * A + k];
      batch.reward[r] = reward_[i];
      for (int k = 0; k < S; ++k) batch.next_obs[r * S + k] = next_obs_[i * S + k];
      batch.not_done[r] = not_done_[i];
    }
  }

 private:
  std::size_t capacity_;
  std::size_t next_ = 0;
  bool full_ = false;
  std::vector<float> obs_, act_, reward_, next_obs_, not_done_;
};

}  // namespace csro::collect
