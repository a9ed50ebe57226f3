// Grouping runs by (env, algo) and the statistics over seeds that the report prints and plots.
// The spread is the sample standard deviation (denominator n - 1), 0 when there is one seed.
#pragma once

#include <cstdint>
#include <span>
#include <string>
#include <utility>
#include <vector>

#include "engine/report/run_data.hpp"

namespace csro::report {

struct MeanStd {
  double mean = 0, std = 0;  // std: sample standard deviation, 0 for n = 1
  int n = 0;
};
MeanStd mean_std(std::span<const double> values);

// The seeds of one configuration: the runs of one (env, algo) that agree on every key that
// differs between that env and algo's runs (a grid sweep's point), sorted by seed.
struct Group {
  std::string env, algo;
  // the differing keys and this group's values, in schema order ("algo.club_loss_weight",
  // "5.0"); empty when every run of the (env, algo) has one config
  std::vector<std::pair<std::string, std::string>> keys;
  std::string label;  // algo, then the keys: "csro club_loss_weight=5.0"
  std::vector<const Run*> runs;
};

// The keys of a config that can change results, with their values as config.toml writes them:
// every key in the config hash (config::hash_hex) but util.seed, the repeat a group averages over.
// (util.threads, util.out_dir, util.checkpoint_every and data.dir are outside the hash.)
std::vector<std::pair<std::string, std::string>> result_keys(const config::Config& cfg);

// Groups sorted by env, then algo, then the differing keys' values (numbers by value). The runs
// of one (env, algo) are split by the keys whose values differ between them (read from each
// run's config.toml). Throws csro::Error when two runs of one group share a seed: with the same
// config hash (the same run given twice under two directories) or different ones whose
// config.toml show no differing key (or that have no config.toml to tell them apart).
std::vector<Group> group_runs(const std::vector<Run>& runs);

// The envs of `groups` in order, each with its groups.
std::vector<std::pair<std::string, std::vector<const Group*>>> by_env(
    const std::vector<Group>& groups);

// A learning curve over seeds: at each training-step count that every seed evaluated.
struct Band {
  std::vector<std::int64_t> steps;
  std::vector<double> mean, std;
};
// Throws when the seeds share no evaluated step.
Band curve_band(const Group& g, int protocol);

struct Summary {
  int n = 0;                                 // seeds
  std::array<MeanStd, kNumProtocols> final;  // results.json test_return
  MeanStd gap;                               // offline - np_online, per seed
  MeanStd wall;                              // wall_seconds
  std::vector<std::pair<std::string, MeanStd>>
      stages;  // stage_seconds, union over seeds, first-seen order
  int iteration_min = 0, iteration_max = 0;
};
Summary summarize(const Group& g);

}  // namespace csro::report
