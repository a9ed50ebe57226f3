#include "engine/data/dataset_checks.hpp"

#include <cmath>

namespace csro {

void check_finite_values(const std::string& file, const char* key, std::span<const float> v,
                         std::size_t width) {
  for (std::size_t i = 0; i < v.size(); ++i) {
    if (!std::isfinite(v[i])) {
      throw_dataset_error(
          file, key,
          width == 1 ? fmt::format("non-finite value at row {}", i)
                     : fmt::format("non-finite value at row {}, column {}", i / width, i % width),
          "finite float32", fmt::format("{}", v[i]));
    }
  }
}

void check_transition_flags(const std::string& file, const TransitionArrays& d) {
  const std::size_t n = d.rewards.size();
  for (std::size_t i = 0; i < n; ++i) {
    if (d.terminals[i] > 1)
      throw_dataset_error(file, "terminals", fmt::format("bad flag at row {}", i), "0 or 1",
                          fmt::format("{}", d.terminals[i]));
    if (d.timeouts[i] > 1)
      throw_dataset_error(file, "timeouts", fmt::format("bad flag at row {}", i), "0 or 1",
                          fmt::format("{}", d.timeouts[i]));
    if (d.timeouts[i] == 1 && d.terminals[i] == 0) {
      throw_dataset_error(
          file, "timeouts",
          fmt::format("row {} is a time-limit end but 'terminals' is 0 there (spec 7.2: every "
                      "trajectory's last transition is terminal)",
                      i));
    }
    if (d.behavior_step[i] < 0) {
      throw_dataset_error(file, "behavior_step", fmt::format("row {}", i), "a checkpoint step >= 0",
                          fmt::format("{}", d.behavior_step[i]));
    }
  }
  if (n > 0 && d.terminals[n - 1] != 1) {
    throw_dataset_error(
        file, "terminals",
        fmt::format("the last transition (row {}) must end a trajectory (spec 7.2)", n - 1), "1",
        fmt::format("{}", d.terminals[n - 1]));
  }
}

void check_dataset_info(const std::string& file, const DatasetInfo& info) {
  if (info.obs_dim < 1)
    throw_dataset_error(file, "obs_dim", "bad attribute", ">= 1", fmt::format("{}", info.obs_dim));
  if (info.act_dim < 1)
    throw_dataset_error(file, "act_dim", "bad attribute", ">= 1", fmt::format("{}", info.act_dim));
  if (info.task_index < 0) {
    throw_dataset_error(file, "task_index", "bad attribute", ">= 0",
                        fmt::format("{}", info.task_index));
  }
  check_finite_values(file, "task_params", info.task_params, 1);
}

void validate_dataset(const std::string& file, const DatasetInfo& info, const TransitionArrays& d) {
  check_dataset_info(file, info);
  const std::size_t n = d.rewards.size();
  const auto s = static_cast<std::size_t>(info.obs_dim);
  const auto a = static_cast<std::size_t>(info.act_dim);
  if (n == 0) throw_dataset_error(file, "rewards", "empty dataset", "at least 1 transition", "0");
  if (n > 0xffffffffull)
    throw_dataset_error(file, "rewards", "too many transitions", "at most 2^32 - 1",
                        fmt::format("{}", n));
  check_value_count(file, "observations", d.observations, n, s);
  check_value_count(file, "actions", d.actions, n, a);
  check_value_count(file, "next_observations", d.next_observations, n, s);
  check_value_count(file, "terminals", d.terminals, n, 1);
  check_value_count(file, "timeouts", d.timeouts, n, 1);
  check_value_count(file, "behavior_step", d.behavior_step, n, 1);
  check_finite_values(file, "observations", d.observations, s);
  check_finite_values(file, "actions", d.actions, a);
  check_finite_values(file, "rewards", d.rewards, 1);
  check_finite_values(file, "next_observations", d.next_observations, s);
  check_transition_flags(file, d);
}

}  // namespace csro
