// Offline data collection (spec 7.1): one SAC behaviour agent per task, trained on that task
// alone, whose evaluation rollouts at checkpoint labels become the task's dataset.
//
//   config::Config cfg = config::load_file("configs/point_robot.toml");
//   ThreadPool pool(cfg.util.threads);
//   collect::Result r = collect::collect<envs::PointRobot>(cfg, pool, "runs/point");
//
// Each task runs the schedule of task_schedule.hpp; its outputs go where paths.hpp says, and
// collect.csv and collect_timing.csv are gathered from the task logs (logs.hpp). A task's dataset
// is written last, so its presence marks the task done.
//
// Determinism: each task's randomness comes only from Rng streams keyed by (collect.seed, purpose,
// task) and each agent computes on its own ThreadPool(1) (task_schedule.hpp), so every file
// except collect_timing.csv has the same bytes for any thread count. Tasks are handed out one at a
// time to `pool`'s threads and, with Options::reach = all_ranks under mpirun, to those of every
// rank (engine/dist/work_queue.hpp).
//
// Resume: a task whose dataset exists with this config's dataset hash (plan.hpp; and whose task
// log exists) is skipped; a dataset written by another config is an error naming the file, never
// overwritten.
#pragma once

#include <chrono>
#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <memory>
#include <string>
#include <utility>
#include <vector>

#include "engine/collect/logs.hpp"
#include "engine/collect/paths.hpp"
#include "engine/collect/plan.hpp"
#include "engine/collect/task_schedule.hpp"
#include "engine/config/config.hpp"
#include "engine/core/atomic_file.hpp"
#include "engine/core/dir_lock.hpp"
#include "engine/core/error.hpp"
#include "engine/core/fatal.hpp"
#include "engine/core/thread_pool.hpp"
#include "engine/dist/work_queue.hpp"
#include "engine/dist/world.hpp"
#include "engine/rl/sac_behavior.hpp"
#include "envs/env.hpp"

namespace csro::collect {

struct Options {
  bool progress = true;  // draw a Progress bar on progress_out
  std::FILE* progress_out = stderr;
  std::vector<int> tasks;  // the tasks to collect (a shard); empty = all env.n_tasks
  // all_ranks: spread the tasks over the ranks of an MPI job (collective; rank 0 writes the
  // summaries); this_process inside a unit of a larger job (a sweep's run)
  dist::Reach reach = dist::Reach::this_process;
};

namespace detail {

template <envs::Env E, int H>
Result collect_with(const config::Config& cfg, ThreadPool& pool,
                    const std::filesystem::path& run_dir, const Options& opt) {
  const auto start = std::chrono::steady_clock::now();
  const std::filesystem::path cdir = collection_dir(cfg, run_dir);
  const bool spread = opt.reach == dist::Reach::all_ranks && dist::distributed();
  const std::string hash = dataset_hash(cfg);
  const std::vector<std::int64_t> labels = dataset_labels(cfg);

  // Rank 0 (or the one process) locks a shared collection, clears its temporaries and decides
  // which tasks remain; in an MPI job the others wait for its list.
  Result result;
  std::unique_ptr<DirLock> shared;
  auto plan = [&] {
    const std::vector<int> tasks = requested_tasks(cfg, opt.tasks);
    shared = lock_shared_collection(cfg, run_dir);
    std::filesystem::create_directories(dataset_dir(cfg, cdir));
    std::filesystem::create_directories(cdir / "behavior");
    std::string todo;
    for (int t : tasks) {
      if (task_done(cfg, cdir, t, hash))
        result.skipped.push_back(t);
      else
        todo += std::to_string(t) + " ";
    }
    return todo;
  };
  const std::vector<int> todo = parse_task_list(spread ? dist::decide_on_root(plan) : plan());

  // one bar on rank 0: by env step here, by finished task in an MPI job (a rank sees its own steps)
  const auto steps_per_task = static_cast<std::uint64_t>(cfg.collect.total_steps);
  const auto total_steps = static_cast<std::uint64_t>(todo.size()) * steps_per_task;
  auto bar = [&](bool shown) { return shown && opt.progress ? opt.progress_out : nullptr; };
  StepMeter step_meter(bar(!spread), total_steps);
  StepMeter task_meter(bar(spread && dist::is_root()), total_steps);
  const dist::Job job{
      .units = todo.size(),
      .work =
          [&](std::size_t i) {
            return encode_timing(
                run_task<E, H>(cfg, cdir, todo[i], hash, labels, step_meter).timing);
          },
      .name = [&](std::size_t i) { return "task " + std::to_string(todo[i]); },
      .on_done = [&](const dist::UnitRecord&, std::size_t) { task_meter.add(steps_per_task); }};
  const std::vector<dist::UnitRecord> records = dist::run_units(job, pool, opt.reach);

  // rank 0 gathers the task logs (from whichever rank wrote them) and writes the summaries
  auto summarise = [&] {
    for (int t : requested_tasks(cfg, opt.tasks))
      for (const EvalRow& r : read_task_log(task_log_path(cdir, t), t)) result.rows.push_back(r);
    for (const dist::UnitRecord& r : records) {
      TaskTiming k = decode_timing(r.payload);
      result.env_steps += k.env_steps;
      result.updates += k.updates;
      result.update_seconds += k.update_seconds;
      result.update_flops += k.update_flops;
      result.timing.push_back(std::move(k));
    }
    result.wall_seconds =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    write_logs(cdir, result);
    if (spread) write_file_atomic(cdir / "mpi_assignment.csv", dist::assignment_csv(job, records));
    return std::string();
  };
  if (spread)
    dist::decide_on_root(summarise);
  else
    summarise();
  const std::string note = todo.empty()
                               ? "all tasks already collected"
                               : "update " + std::to_string(result.update_gflops()) + " GFLOP/s";
  step_meter.finish(note);
  task_meter.finish(note);
  return result;
}

template <envs::Env E, std::size_t... I>
Result dispatch_hidden(const config::Config& cfg, ThreadPool& pool,
                       const std::filesystem::path& run_dir, const Options& opt,
                       std::index_sequence<I...>) {
  Result r;
  const bool found =
      ((cfg.collect.hidden_size == rl::kSacHiddenWidths[I]
            ? (r = collect_with<E, rl::kSacHiddenWidths[I]>(cfg, pool, run_dir, opt), true)
            : false) ||
       ...);
  CSRO_ASSERT(found);  // check_config rejected every other width
  return r;
}

}  // namespace detail

// Every check collect() makes of the config against env E, without writing to the disk: the run
// commands call it before they write anything. Throws csro::Error naming the key.
template <envs::Env E>
void check_config_for(const config::Config& cfg) {
  check_config(cfg, EnvShape{E::kName, E::kObsDim, E::kActDim, E::kMaxSteps});
  check_data_dir(cfg);
  if constexpr (requires { E::kMaxTasks; }) {
    if (cfg.env.n_tasks > E::kMaxTasks) {
      ErrorInfo info;
      info.key = "env.n_tasks";
      info.expected = "at most " + std::to_string(E::kMaxTasks) + " for " + std::string(E::kName);
      info.found = std::to_string(cfg.env.n_tasks);
      throw Error(info);
    }
  }
}

// Collects every task's dataset (env.n_tasks tasks, train and test alike, or opt.tasks); see the
// header comment. collect.csv then lists the tasks collected by this call. Throws csro::Error on a
// bad config, a dataset of another config or an I/O failure.
template <envs::Env E>
Result collect(const config::Config& cfg, ThreadPool& pool, const std::filesystem::path& run_dir,
               const Options& opt = {}) {
  check_config_for<E>(cfg);
  return detail::dispatch_hidden<E>(cfg, pool, run_dir, opt,
                                    std::make_index_sequence<std::size(rl::kSacHiddenWidths)>{});
}

}  // namespace csro::collect
