// The offline data of a meta-run: which tasks train and which test (the interpolated split,
// envs/env.hpp), and the transitions of each task's dataset the reference loader keeps.
#pragma once

#include <algorithm>
#include <cstdint>
#include <filesystem>
#include <memory>
#include <string>
#include <utility>
#include <vector>

#include <fmt/format.h>

#include "engine/collect/collect.hpp"
#include "engine/config/config.hpp"
#include "engine/core/error.hpp"
#include "engine/data/dataset.hpp"
#include "envs/env.hpp"

namespace csro::pipeline {

struct TaskSplit {
  std::vector<int> train, eval;
};

inline TaskSplit split_tasks(const config::Config& cfg, const std::string& file) {
  TaskSplit s;
  s.train.resize(static_cast<std::size_t>(cfg.env.n_train_tasks));
  s.eval.resize(static_cast<std::size_t>(cfg.env.n_eval_tasks));
  if (!envs::interpolated_split(cfg.env.n_tasks, cfg.env.n_train_tasks, cfg.env.n_eval_tasks,
                                s.train, s.eval))
    throw Error(
        {.file = file,
         .key = "env.n_eval_tasks",
         .expected = "n_train_tasks + n_eval_tasks = n_tasks with every test task index < n_tasks",
         .found = fmt::format("{} + {} for {} tasks", cfg.env.n_train_tasks, cfg.env.n_eval_tasks,
                              cfg.env.n_tasks)});
  return s;
}

// The transitions the reference loader reads (spec 7.2): labels in range(start, stop, step) and
// the first n_trj trajectories of each label.
inline std::unique_ptr<TaskBuffer> select_trajectories(const TaskBuffer& all,
                                                       const std::vector<std::int64_t>& range,
                                                       int n_trj, const std::string& origin) {
  const TransitionArrays a = all.arrays();
  const std::size_t S = all.obs_dim(), A = all.act_dim();
  std::vector<float> obs, act, rew, next;
  std::vector<std::uint8_t> term, tout;
  std::vector<std::int32_t> step;
  std::vector<std::pair<std::int64_t, int>> seen;  // (label, trajectories kept)
  std::size_t begin = 0;
  for (std::size_t i = 0; i < all.size(); ++i) {
    if (!a.terminals[i]) continue;
    const std::int64_t label = a.behavior_step[i];
    const bool in_range =
        label >= range[0] && label < range[1] && (label - range[0]) % range[2] == 0;
    auto it =
        std::find_if(seen.begin(), seen.end(), [&](const auto& p) { return p.first == label; });
    if (it == seen.end()) it = seen.insert(seen.end(), {label, 0});
    if (in_range && it->second < n_trj) {
      ++it->second;
      obs.insert(obs.end(), a.observations.begin() + static_cast<std::ptrdiff_t>(begin * S),
                 a.observations.begin() + static_cast<std::ptrdiff_t>((i + 1) * S));
      act.insert(act.end(), a.actions.begin() + static_cast<std::ptrdiff_t>(begin * A),
                 a.actions.begin() + static_cast<std::ptrdiff_t>((i + 1) * A));
      next.insert(next.end(), a.next_observations.begin() + static_cast<std::ptrdiff_t>(begin * S),
                  a.next_observations.begin() + static_cast<std::ptrdiff_t>((i + 1) * S));
      rew.insert(rew.end(), a.rewards.begin() + static_cast<std::ptrdiff_t>(begin),
                 a.rewards.begin() + static_cast<std::ptrdiff_t>(i + 1));
      term.insert(term.end(), a.terminals.begin() + static_cast<std::ptrdiff_t>(begin),
                  a.terminals.begin() + static_cast<std::ptrdiff_t>(i + 1));
      tout.insert(tout.end(), a.timeouts.begin() + static_cast<std::ptrdiff_t>(begin),
                  a.timeouts.begin() + static_cast<std::ptrdiff_t>(i + 1));
      step.insert(step.end(), a.behavior_step.begin() + static_cast<std::ptrdiff_t>(begin),
                  a.behavior_step.begin() + static_cast<std::ptrdiff_t>(i + 1));
    }
    begin = i + 1;
  }
  if (rew.empty())
    throw Error({.file = origin,
                 .key = "behavior_step",
                 .expected = fmt::format("trajectories with labels in range({}, {}, {})", range[0],
                                         range[1], range[2]),
                 .found = "none"});
  return std::make_unique<TaskBuffer>(
      all.info(), TransitionArrays{obs, act, rew, next, term, tout, step}, origin);
}

// Every task's dataset (train and test) of a run directory, validated for widths, env and the
// hash of the config that collected it, then cut to the configured trajectories.
struct TaskData {
  std::vector<std::unique_ptr<TaskBuffer>> train, eval;
};
template <class E>
TaskData load_task_data(const config::Config& cfg, const std::filesystem::path& dir,
                        const TaskSplit& split) {
  const std::string data_hash = collect::dataset_hash(cfg);
  const DatasetExpect expect{E::kObsDim, E::kActDim, data_hash, E::kName,
                             static_cast<std::size_t>(cfg.data.replay_buffer_size)};
  auto load = [&](int task, const std::vector<std::int64_t>& range) {
    const std::filesystem::path path = collect::dataset_path(cfg, dir, task);
    return select_trajectories(load_dataset(path, expect), range, cfg.data.n_trj, path.string());
  };
  TaskData d;
  for (int t : split.train) d.train.push_back(load(t, cfg.data.train_epoch));
  for (int t : split.eval) d.eval.push_back(load(t, cfg.data.eval_epoch));
  return d;
}

}  // namespace csro::pipeline
