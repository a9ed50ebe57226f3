// What a collection reports: one evaluation row per (task, label), kept in the task's log
// (read back on resume) and gathered into collect.csv, and the wall-clock figures of the tasks
// run now (collect_timing.csv, kept apart: not deterministic).
#pragma once

#include <cstdint>
#include <filesystem>
#include <span>
#include <string>
#include <utility>
#include <vector>

namespace csro::collect {

// One evaluation of one task's behaviour policy.
struct EvalRow {
  int task = 0;
  std::int64_t label = 0;           // S
  std::int64_t step = 0;            // the env step count when it ran
  double det_return = 0.0;          // mean over det_eval_episodes (NaN if none)
  double sample_return_mean = 0.0;  // mean over sample_eval_episodes (NaN if not in the dataset)
};

// Wall-clock figures of one task run now (not written for skipped tasks).
struct TaskTiming {
  int task = 0;
  std::int64_t env_steps = 0;  // training steps (evaluation steps excluded)
  std::int64_t updates = 0;
  double wall_seconds = 0.0;    // the whole task, evaluation and files included
  double update_seconds = 0.0;  // inside SacAgent::update
  double update_flops = 0.0;    // dense-layer FLOPs of all updates
  std::vector<std::pair<std::int64_t, double>> eval_wall;  // (label, seconds since task start)
};

struct Result {
  std::vector<EvalRow> rows;       // every task, sorted by (task, label)
  std::vector<TaskTiming> timing;  // tasks run now, by task
  std::vector<int> skipped;        // tasks found complete
  double wall_seconds = 0.0;
  // totals over the tasks run now; update_gflops = flops / summed update seconds (per core)
  std::int64_t env_steps = 0, updates = 0;
  double update_seconds = 0.0, update_flops = 0.0;
  double update_gflops() const noexcept {
    return update_seconds > 0 ? update_flops / update_seconds * 1e-9 : 0.0;
  }
};

// A task's log: the header task,label,step,det_return,sample_return_mean, then its rows.
void write_task_log(const std::filesystem::path& path, std::span<const EvalRow> rows);
// Reads a log write_task_log wrote for `task`; csro::Error naming the file and line otherwise
// (a row must be exactly as the writer prints it, so a resumed collect.csv has the same bytes).
std::vector<EvalRow> read_task_log(const std::filesystem::path& path, int task);
// collect.csv and collect_timing.csv (atomically); a call that collected nothing rewrites neither
// when collect.csv already has these rows (every run of a sweep checks the shared collection).
void write_logs(const std::filesystem::path& run_dir, const Result& result);
// A finished task's wall-clock figures as they travel from its rank to rank 0.
std::string encode_timing(const TaskTiming& t);
TaskTiming decode_timing(const std::string& text);

}  // namespace csro::collect
