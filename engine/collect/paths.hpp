// Where a collection's files go. The collection directory <cdir> is data.dir, or the run
// directory when that is "" (a sweep points every (algo, seed) run at one collection this way):
//   <cdir>/datasets/task_<NN>.h5            the offline dataset
//   <cdir>/behavior/task_<NN>_step_<S>.ckpt actor and critics (SacAgent::save)
//   <cdir>/behavior/task_<NN>.csv           the task's evaluation rows (read back on resume)
//   <cdir>/collect.csv                      task,label,step,det_return,sample_return_mean
//                                           (sorted by task and label; deterministic)
//   <cdir>/collect_timing.csv               wall-clock and throughput, per task of this run
#pragma once

#include <cstdint>
#include <filesystem>
#include <memory>

#include "engine/config/config.hpp"
#include "engine/core/dir_lock.hpp"

namespace csro::collect {

// data.dir, or run_dir when it is "": where every output of collection goes.
std::filesystem::path collection_dir(const config::Config& cfg,
                                     const std::filesystem::path& run_dir);
// data.dir, when set, must be a directory or not exist yet (csro::Error naming data.dir).
void check_data_dir(const config::Config& cfg);
// A shared collection (data.dir, not run_dir itself) is locked for the whole collection, waiting
// for whoever holds it (a run that waited then finds the tasks done), and its leftover
// temporaries are cleared under that lock. Null when there is no shared collection: run_dir's
// own lock (held by the command) covers it.
std::unique_ptr<DirLock> lock_shared_collection(const config::Config& cfg,
                                                const std::filesystem::path& run_dir);
std::filesystem::path dataset_dir(const config::Config& cfg, const std::filesystem::path& run_dir);
std::filesystem::path dataset_path(const config::Config& cfg, const std::filesystem::path& run_dir,
                                   int task);
std::filesystem::path checkpoint_path(const std::filesystem::path& run_dir, int task,
                                      std::int64_t label);
std::filesystem::path task_log_path(const std::filesystem::path& run_dir, int task);

}  // namespace csro::collect
