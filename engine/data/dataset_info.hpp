// What one task's offline dataset holds: its task-level attributes and its N transitions as
// borrowed row-major arrays (the file layout is in dataset_file.hpp).
#pragma once

#include <cstdint>
#include <span>
#include <string>
#include <vector>

namespace csro {

// 2: the checksum attribute (version 1 files have none; they are refused, naming the version)
inline constexpr std::int32_t kDatasetFormatVersion = 2;

// The task-level attributes of a dataset file.
struct DatasetInfo {
  std::string env_name;
  std::int32_t task_index = 0;
  std::vector<float> task_params;  // the task's parameters, e.g. the goal (may be empty)
  std::int32_t obs_dim = 0;
  std::int32_t act_dim = 0;
  std::string config_hash;
  std::int32_t format_version = kDatasetFormatVersion;  // the writer always writes the current one
};

// N transitions as borrowed row-major arrays.
struct TransitionArrays {
  std::span<const float> observations;          // N x obs_dim
  std::span<const float> actions;               // N x act_dim
  std::span<const float> rewards;               // N
  std::span<const float> next_observations;     // N x obs_dim
  std::span<const std::uint8_t> terminals;      // N, 0 or 1
  std::span<const std::uint8_t> timeouts;       // N, 0 or 1, only where terminals is 1
  std::span<const std::int32_t> behavior_step;  // N, >= 0
};

}  // namespace csro
