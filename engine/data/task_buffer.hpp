// TaskBuffer: one task's transitions in memory, which meta-training samples batches from
// (spec 7.2).
//
// Row-major storage means B sampled rows of width S are exactly a column-major S x B matrix, the
// batch-as-columns layout of the learners (one sample per column, contiguous).
#pragma once

#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <span>
#include <string>
#include <vector>

#include "engine/data/dataset_info.hpp"

namespace csro {

class Rng;
struct DatasetExpect;

// Where TaskBuffer::sample writes a batch of B rows (all caller-owned, row-major).
struct BatchOut {
  float* observations = nullptr;       // B x obs_dim
  float* actions = nullptr;            // B x act_dim
  float* rewards = nullptr;            // B
  float* next_observations = nullptr;  // B x obs_dim
  float* terminals = nullptr;          // B, 0.0f or 1.0f (ready for 1 - d masks)
  std::uint32_t* rows = nullptr;       // optional: the sampled row indices
};

// One task's transitions, contiguous, immutable after construction.
class TaskBuffer {
 public:
  // Validates and copies (the same checks as the loader); throws csro::Error naming `origin`.
  TaskBuffer(DatasetInfo info, const TransitionArrays& data, const std::string& origin = "memory");

  std::size_t size() const noexcept { return rewards_.size(); }
  std::size_t obs_dim() const noexcept { return static_cast<std::size_t>(info_.obs_dim); }
  std::size_t act_dim() const noexcept { return static_cast<std::size_t>(info_.act_dim); }
  const DatasetInfo& info() const noexcept { return info_; }
  std::span<const float> task_params() const noexcept { return info_.task_params; }
  TransitionArrays arrays() const noexcept;

  // B rows uniformly with replacement (spec 7.2), row i = rng.below(size()), drawn in order.
  // No allocation; the same Rng state gives the same rows. size() > 0 always holds.
  void sample(Rng& rng, std::size_t batch, const BatchOut& out) const noexcept;

 private:
  friend TaskBuffer load_dataset(const std::filesystem::path&, const DatasetExpect&);
  TaskBuffer() = default;

  DatasetInfo info_;
  std::vector<float> obs_, act_, rewards_, next_obs_;
  std::vector<std::uint8_t> terminals_, timeouts_;
  std::vector<std::int32_t> behavior_step_;
};

}  // namespace csro
