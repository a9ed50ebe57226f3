// The pipeline commands as the CLI calls them: one function each, given a resolved config.
// They dispatch on the config's env and learner names (pipeline/dispatch.hpp) to the stages
// (pipeline/stages.hpp), and are the only translation unit that instantiates every pair.
#pragma once

#include <cstdint>
#include <filesystem>
#include <string>
#include <utility>
#include <vector>

#include "engine/config/config.hpp"
#include "engine/core/dir_lock.hpp"
#include "engine/dist/work_queue.hpp"

namespace csro::pipeline {

// Every check `csro run` makes before writing anything (env, learner, sizes, collection).
void check_runnable(const config::Config& cfg, const std::string& file);
// The checks of `csro collect` (env and collection only: any algo.name may use its datasets).
void check_collectable(const config::Config& cfg, const std::string& file);

// `csro run`: collect, meta-train, meta-test, results.json in `dir` (resumes). reach: all_ranks
// when this is the whole command of an MPI job (rank 0 claims the directory and trains; every
// rank collects), this_process for one run of a sweep. interactive: progress bars and the final
// table.
int run(const config::Config& cfg, const std::string& file, const std::filesystem::path& dir,
        DirLock::Wait wait, dist::Reach reach, bool interactive = true);

// `csro collect`: only the datasets (spread over the ranks of an MPI job).
int collect(const config::Config& cfg, const std::string& file, const std::filesystem::path& dir,
            DirLock::Wait wait);

// One run of `csro sweep`: its config, exactly as `csro run --seed S --set algo.name=A
// --set KEY=V...` resolves it, and its grid point: each --grid key with the run's value as
// config.toml writes it ({"algo.club_loss_weight", "5.0"}), in --grid order; empty without --grid.
struct SweepRun {
  config::Config cfg;
  std::vector<std::pair<std::string, std::string>> point;
};

// The run's directory name under the sweep's root. Without a grid point <stem>-<algo>-seed<S>,
// the names of every earlier sweep (so those resume); with one,
// <stem>-<algo>-<name>=<value>[-<name>=<value>...]-seed<S>, e.g.
// point_robot-csro-club_loss_weight=5.0-seed0: <name> is the key without its table when no other
// key of the schema has that name (else the whole key, "algo.batch_size"), <value> the value as
// config.toml writes it with a string's quotes dropped, a list's brackets and spaces dropped and
// its commas made '_', and any other character outside [A-Za-z0-9._+-] made '_'.
std::string sweep_run_name(const std::string& stem, const SweepRun& run);

// The label of a grid point in the table and the progress lines: "club_loss_weight=5.0 ..."
// (names and values as in sweep_run_name), "" without a grid.
std::string grid_label(const std::vector<std::pair<std::string, std::string>>& point);

// `csro sweep`: `runs` holds each run (algo-major, then the grid points in --grid order with the
// first --grid slowest, then seed-minor); one shared collection in <root>/collect, then the
// runs, `jobs` at a time. `grid_keys` are the --grid keys in order (sweep.csv and the table gain
// a column each, and group mean +- std by algo and grid point).
int sweep(std::vector<SweepRun> runs, const std::string& file, const std::filesystem::path& root,
          const std::vector<std::string>& algos, const std::vector<std::int64_t>& seeds,
          const std::vector<std::string>& grid_keys, int jobs, DirLock::Wait wait);

}  // namespace csro::pipeline
