// DatasetBuilder: one task's trajectories collected in memory, then written as its dataset file.
#pragma once

#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <span>
#include <vector>

#include "engine/data/dataset_info.hpp"

namespace csro {

// Collects trajectories in memory, then writes them in one go.
//
//   DatasetBuilder b(info);
//   for each step: b.add(obs, act, r, next_obs, behavior_step);
//   at each episode end: b.end_trajectory(/*time_limit=*/t == max_steps);
//   b.write(path);
class DatasetBuilder {
 public:
  explicit DatasetBuilder(DatasetInfo info);

  // One transition; obs/next_obs have obs_dim values and action act_dim (else csro::Error).
  void add(std::span<const float> obs, std::span<const float> action, float reward,
           std::span<const float> next_obs, std::int32_t behavior_step);
  // Closes the open trajectory: its last transition gets terminal 1 (and timeout 1 when it ended
  // at the time limit). Throws if no transition was added since the last end.
  void end_trajectory(bool time_limit);
  // A whole trajectory of T = rewards.size() transitions, then end_trajectory(time_limit).
  void add_trajectory(std::span<const float> observations, std::span<const float> actions,
                      std::span<const float> rewards, std::span<const float> next_observations,
                      std::int32_t behavior_step, bool time_limit);

  std::size_t size() const noexcept { return rewards_.size(); }
  const DatasetInfo& info() const noexcept { return info_; }
  // Views of what was added so far (valid until the next add).
  TransitionArrays arrays() const noexcept;
  // Throws if a trajectory is still open, then write_dataset(path, info(), arrays()).
  void write(const std::filesystem::path& path) const;

 private:
  DatasetInfo info_;
  std::vector<float> obs_, act_, rewards_, next_obs_;
  std::vector<std::uint8_t> terminals_, timeouts_;
  std::vector<std::int32_t> behavior_step_;
  std::size_t open_ = 0;  // transitions since the last end_trajectory
};

}  // namespace csro
