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

// The seeds of one (env, algo), sorted by seed.
struct Group {
  std::string env, algo;
  std::vector<const Run*> runs;
};

// Groups sorted by env, then algo. Throws csro::Error when two runs share (env, algo, seed):
// with different config hashes (runs of different configs) or the same one (the same run given
// twice under two directories).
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
