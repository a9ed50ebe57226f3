#include "engine/data/dataset_builder.hpp"

#include <string>
#include <utility>

#include <fmt/format.h>

#include "engine/data/dataset_checks.hpp"
#include "engine/data/dataset_error.hpp"
#include "engine/data/dataset_file.hpp"

namespace csro {

DatasetBuilder::DatasetBuilder(DatasetInfo info) : info_(std::move(info)) {
  check_dataset_info("dataset builder", info_);
}

void DatasetBuilder::add(std::span<const float> obs, std::span<const float> action, float reward,
                         std::span<const float> next_obs, std::int32_t behavior_step) {
  const auto s = static_cast<std::size_t>(info_.obs_dim);
  const auto a = static_cast<std::size_t>(info_.act_dim);
  const std::string origin = "dataset builder";
  check_value_count(origin, "observations", obs, 1, s);
  check_value_count(origin, "actions", action, 1, a);
  check_value_count(origin, "next_observations", next_obs, 1, s);
  obs_.insert(obs_.end(), obs.begin(), obs.end());
  act_.insert(act_.end(), action.begin(), action.end());
  rewards_.push_back(reward);
  next_obs_.insert(next_obs_.end(), next_obs.begin(), next_obs.end());
  terminals_.push_back(0);
  timeouts_.push_back(0);
  behavior_step_.push_back(behavior_step);
  ++open_;
}

void DatasetBuilder::end_trajectory(bool time_limit) {
  if (open_ == 0)
    throw_dataset_error("dataset builder", "terminals",
                        "end_trajectory with no transition since the last end");
  terminals_.back() = 1;
  timeouts_.back() = time_limit ? 1 : 0;
  open_ = 0;
}

void DatasetBuilder::add_trajectory(std::span<const float> observations,
                                    std::span<const float> actions, std::span<const float> rewards,
                                    std::span<const float> next_observations,
                                    std::int32_t behavior_step, bool time_limit) {
  const auto s = static_cast<std::size_t>(info_.obs_dim);
  const auto a = static_cast<std::size_t>(info_.act_dim);
  const std::size_t t = rewards.size();
  const std::string origin = "dataset builder";
  if (t == 0)
    throw_dataset_error(origin, "rewards", "empty trajectory", "at least 1 transition", "0");
  check_value_count(origin, "observations", observations, t, s);
  check_value_count(origin, "actions", actions, t, a);
  check_value_count(origin, "next_observations", next_observations, t, s);
  for (std::size_t i = 0; i < t; ++i) {
    add(observations.subspan(i * s, s), actions.subspan(i * a, a), rewards[i],
        next_observations.subspan(i * s, s), behavior_step);
  }
  end_trajectory(time_limit);
}

TransitionArrays DatasetBuilder::arrays() const noexcept {
  return {obs_, act_, rewards_, next_obs_, terminals_, timeouts_, behavior_step_};
}

void DatasetBuilder::write(const std::filesystem::path& path) const {
  if (open_ != 0) {
    throw_dataset_error(
        path.string(), "terminals",
        fmt::format("a trajectory of {} transitions is still open (call end_trajectory)", open_));
  }
  write_dataset(path, info_, arrays());
}

}  // namespace csro
