#include "engine/data/task_buffer.hpp"

#include <cstring>
#include <utility>

#include "engine/core/fatal.hpp"
#include "engine/core/rng.hpp"
#include "engine/data/dataset_checks.hpp"

namespace csro {

TaskBuffer::TaskBuffer(DatasetInfo info, const TransitionArrays& data, const std::string& origin)
    : info_(std::move(info)) {
  validate_dataset(origin, info_, data);
  obs_.assign(data.observations.begin(), data.observations.end());
  act_.assign(data.actions.begin(), data.actions.end());
  rewards_.assign(data.rewards.begin(), data.rewards.end());
  next_obs_.assign(data.next_observations.begin(), data.next_observations.end());
  terminals_.assign(data.terminals.begin(), data.terminals.end());
  timeouts_.assign(data.timeouts.begin(), data.timeouts.end());
  behavior_step_.assign(data.behavior_step.begin(), data.behavior_step.end());
}

TransitionArrays TaskBuffer::arrays() const noexcept {
  return {obs_, act_, rewards_, next_obs_, terminals_, timeouts_, behavior_step_};
}

void TaskBuffer::sample(Rng& rng, std::size_t batch, const BatchOut& out) const noexcept {
  CSRO_ASSERT(!rewards_.empty());
  CSRO_ASSERT(out.observations != nullptr && out.actions != nullptr && out.rewards != nullptr &&
              out.next_observations != nullptr && out.terminals != nullptr);
  const auto n = static_cast<std::uint32_t>(rewards_.size());
  const std::size_t s = obs_dim();
  const std::size_t a = act_dim();
  for (std::size_t b = 0; b < batch; ++b) {
    const std::uint32_t i = rng.below(n);
    std::memcpy(out.observations + b * s, obs_.data() + std::size_t{i} * s, s * sizeof(float));
    std::memcpy(out.actions + b * a, act_.data() + std::size_t{i} * a, a * sizeof(float));
    out.rewards[b] = rewards_[i];
    std::memcpy(out.next_observations + b * s, next_obs_.data() + std::size_t{i} * s,
                s * sizeof(float));
    out.terminals[b] = terminals_[i] != 0 ? 1.0f : 0.0f;
    if (out.rows != nullptr) out.rows[b] = i;
  }
}

}  // namespace csro
