// What a collection is before anything runs: the checks of the config against the compiled env
// and agents, the dataset hash that marks whose datasets are whose, the checkpoint labels that
// go into the datasets, and which tasks remain to be collected.
//
// The dataset hash covers [env], [collect] (collect.seed, not util.seed: the learner's seeds
// share one collection, as in the reference) and the [data] keys that shape what is written
// (sample, train_epoch, eval_epoch), not data.dir, n_trj or replay_buffer_size, which only the
// loader reads.
#pragma once

#include <cstdint>
#include <filesystem>
#include <string>
#include <string_view>
#include <vector>

#include "engine/config/config.hpp"

namespace csro::collect {

struct EnvShape {
  std::string_view name;
  int obs_dim, act_dim, max_steps;
};
// Throws csro::Error naming the key: env.name / obs_dim / act_dim / max_path_length disagreeing
// with the compiled env, collect.hidden_size / hidden_layers not compiled, sizes out of reach.
void check_config(const config::Config& cfg, const EnvShape& env);
std::string dataset_hash(const config::Config& cfg);
// The sorted union of the labels of data.train_epoch and data.eval_epoch.
std::vector<std::int64_t> dataset_labels(const config::Config& cfg);
// True when the task is complete (its dataset has this hash and its log exists); false when it
// must run. Throws csro::Error naming the dataset when it exists with another hash.
bool task_done(const config::Config& cfg, const std::filesystem::path& run_dir, int task,
               const std::string& hash);
// opt.tasks sorted and unique, or every task when empty; csro::Error for one out of range.
std::vector<int> requested_tasks(const config::Config& cfg, const std::vector<int>& tasks);
// "3 5 " <-> {3, 5}: the task list rank 0 hands the other ranks.
std::vector<int> parse_task_list(const std::string& text);

}  // namespace csro::collect
