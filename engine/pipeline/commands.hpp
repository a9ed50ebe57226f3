// The pipeline commands as the CLI calls them: one function each, given a resolved config.
// They dispatch on the config's env and learner names (pipeline/dispatch.hpp) to the stages
// (pipeline/stages.hpp), and are the only translation unit that instantiates every pair.
#pragma once

#include <cstdint>
#include <filesystem>
#include <string>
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

// `csro sweep`: `configs` holds each run's config as `csro run` would resolve it (algo-major,
// seed-minor); one shared collection in <root>/collect, then the runs, `jobs` at a time.
int sweep(std::vector<config::Config> configs, const std::string& file,
          const std::filesystem::path& root, const std::vector<std::string>& algos,
          const std::vector<std::int64_t>& seeds, int jobs, DirLock::Wait wait);

}  // namespace csro::pipeline
