#include "engine/collect/plan.hpp"

#include <algorithm>
#include <limits>
#include <sstream>
#include <system_error>

#include <fmt/format.h>

#include "engine/collect/paths.hpp"
#include "engine/core/error.hpp"
#include "engine/data/dataset_file.hpp"
#include "engine/rl/sac_behavior.hpp"

namespace csro::collect {

namespace fs = std::filesystem;

namespace {

[[noreturn]] void reject(std::string key, std::string expected, std::string found,
                         std::string message = {}) {
  ErrorInfo info;
  info.key = std::move(key);
  info.expected = std::move(expected);
  info.found = std::move(found);
  info.message = std::move(message);
  throw Error(info);
}

}  // namespace

void check_config(const config::Config& cfg, const EnvShape& env) {
  const config::EnvConfig& e = cfg.env;
  if (e.name != env.name)
    reject("env.name", fmt::format("\"{}\" (the environment being collected)", env.name),
           fmt::format("\"{}\"", e.name));
  if (e.obs_dim != 0 && e.obs_dim != env.obs_dim)
    reject("env.obs_dim", fmt::format("0 or {} (compiled for {})", env.obs_dim, env.name),
           std::to_string(e.obs_dim));
  if (e.act_dim != 0 && e.act_dim != env.act_dim)
    reject("env.act_dim", fmt::format("0 or {} (compiled for {})", env.act_dim, env.name),
           std::to_string(e.act_dim));
  if (e.max_path_length != env.max_steps)
    reject("env.max_path_length", fmt::format("{} (the time limit of {})", env.max_steps, env.name),
           std::to_string(e.max_path_length));
  rl::check_sac_shape(cfg.collect);
  const std::int64_t replay =
      std::min<std::int64_t>(cfg.collect.replay_capacity, cfg.collect.total_steps);
  if (replay > std::int64_t{1} << 32)
    reject("collect.replay_capacity", "at most 2^32 stored transitions",
           std::to_string(cfg.collect.replay_capacity));
  for (std::int64_t label : dataset_labels(cfg))
    if (label > std::numeric_limits<std::int32_t>::max())
      reject("data.train_epoch", "labels that fit the dataset's int32 behavior_step",
             std::to_string(label));
}

std::string dataset_hash(const config::Config& cfg) {
  // the loader-only [data] keys are reset so changing them keeps the datasets valid
  config::Config copy = cfg;
  const config::DataConfig defaults;
  copy.data.dir = defaults.dir;
  copy.data.n_trj = defaults.n_trj;
  copy.data.replay_buffer_size = defaults.replay_buffer_size;
  static constexpr std::string_view kTables[] = {"env", "data", "collect"};
  return config::hash_hex(copy, kTables);
}

std::vector<std::int64_t> dataset_labels(const config::Config& cfg) {
  std::vector<std::int64_t> out;
  for (const auto* r : {&cfg.data.train_epoch, &cfg.data.eval_epoch})
    if (r->size() == 3 && (*r)[2] > 0)
      for (std::int64_t l = (*r)[0]; l < (*r)[1]; l += (*r)[2]) out.push_back(l);
  std::sort(out.begin(), out.end());
  out.erase(std::unique(out.begin(), out.end()), out.end());
  return out;
}

bool task_done(const config::Config& cfg, const fs::path& run_dir, int task,
               const std::string& hash) {
  const fs::path path = dataset_path(cfg, run_dir, task);
  std::error_code ec;
  if (!fs::exists(path, ec)) return false;
  const DatasetInfo info = read_dataset_info(path);
  if (info.config_hash != hash) {
    ErrorInfo e;
    e.file = path.string();
    e.key = "config_hash";
    e.expected = hash + " (the dataset hash of this config)";
    e.found = info.config_hash;
    e.message =
        "the dataset was collected with another config; use another run directory or remove it";
    throw Error(e);
  }
  if (info.task_index != task || info.env_name != cfg.env.name) {
    ErrorInfo e;
    e.file = path.string();
    e.key = "task_index";
    e.expected = fmt::format("task {} of {}", task, cfg.env.name);
    e.found = fmt::format("task {} of {}", info.task_index, info.env_name);
    throw Error(e);
  }
  // the log is written just before the dataset; without it the task runs again (same bytes)
  return fs::exists(task_log_path(run_dir, task), ec);
}

std::vector<int> requested_tasks(const config::Config& cfg, const std::vector<int>& requested) {
  const int n = cfg.env.n_tasks;
  std::vector<int> tasks = requested;
  if (tasks.empty())
    for (int t = 0; t < n; ++t) tasks.push_back(t);
  std::sort(tasks.begin(), tasks.end());
  tasks.erase(std::unique(tasks.begin(), tasks.end()), tasks.end());
  for (int t : tasks)
    if (t < 0 || t >= n) {
      ErrorInfo info;
      info.key = "tasks";
      info.expected = "task indices in [0, env.n_tasks = " + std::to_string(n) + ")";
      info.found = std::to_string(t);
      throw Error(info);
    }
  return tasks;
}

std::vector<int> parse_task_list(const std::string& text) {
  std::vector<int> tasks;
  std::istringstream in(text);
  for (int t; in >> t;) tasks.push_back(t);
  return tasks;
}

}  // namespace csro::collect
