// What `csro report` reads from a finished run directory, and the parsers for each file.
//
// A run directory is one `csro run` wrote: it holds config.toml (the resolved config), results.json
// (written last, so its presence means the run finished), progress.csv, eval.jsonl and, for runs
// made after they were added, trajectories.jsonl (the context traces) and latents.jsonl (the
// latent probe of the context-shift meter, meter.hpp) and profile.json (the profiling counters,
// engine/core/profile.hpp; timing only, so results.json does not vouch for it). Every parser takes
// the text plus the file
// name it came from, and throws csro::Error (exit code 2) naming that file, the line and the key on
// bad input, so the tests can feed strings and the command feeds files.
#pragma once

#include <array>
#include <cstdint>
#include <filesystem>
#include <istream>
#include <optional>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "engine/config/schema.hpp"

namespace csro::report {

// The protocols in report order (not eval::Protocol's numbering).
enum Proto : int { kNpOnline = 0, kOffline = 1, kPrior = 2 };
inline constexpr int kNumProtocols = 3;
inline constexpr std::array<std::string_view, kNumProtocols> kProtocolNames = {"np_online",
                                                                               "offline", "prior"};
// progress.csv's column per protocol; "Online" is the prior protocol (the reference's naming,
// see engine/pipeline/meta_run.hpp: it writes mean[prior] there)
inline constexpr std::array<std::string_view, kNumProtocols> kProgressColumns = {
    "Average_NpOnlineReturn_all_test_tasks", "Average_OfflineReturn_all_test_tasks",
    "Average_OnlineReturn_all_test_tasks"};
inline constexpr std::string_view kStepsColumn = "Number of train steps total";

struct TaskResult {
  int task = 0;
  std::vector<double> params;  // empty in runs older than task_params
  std::array<double, kNumProtocols> ret{};
};

// results.json
struct Results {
  std::string env, algo, config_hash;
  std::int64_t seed = 0;
  int iteration = 0;
  std::array<double, kNumProtocols> test_return{};
  std::vector<TaskResult> per_task;
  double wall_seconds = 0;
  std::vector<std::pair<std::string, double>> stage_seconds;  // in the file's order
  // "files": the sha256 of the run's progress.csv, eval.jsonl (and trajectories.jsonl) when it
  // finished; load_run checks them. Empty for a results.json written before csro recorded them.
  std::vector<std::pair<std::string, std::string>> file_sha256;
};

// progress.csv: (training steps, test return) of every evaluated iteration, per protocol
struct Curves {
  std::array<std::vector<std::pair<std::int64_t, double>>, kNumProtocols> by_protocol;
};

// eval.jsonl at its last iteration: per test task and protocol the z of the last episode of each
// evaluation run
struct TaskLatent {
  int task = 0;
  std::vector<double> z_np_online, z_offline;  // run 0 (the z PCA figure)
  // per protocol (kNpOnline, ...), the z of every run in increasing run number (empty when the
  // file has no line of that protocol for the task)
  std::array<std::vector<std::vector<double>>, kNumProtocols> runs;
};
struct Latents {
  int iteration = -1;
  std::vector<TaskLatent> tasks;  // in first-seen order
};

// latents.jsonl (the latent probe, engine/eval/latent_probe.hpp): at the final iteration, per test
// task, z's inferred from offline contexts of `rows` transitions drawn uniformly with replacement
// from all of the task's kept transitions (source "offline") and from the transitions of one
// behaviour checkpoint label at a time (source "label").
struct LabelDraws {
  std::int64_t label = 0;
  std::vector<std::vector<double>> z;  // the draws
};
struct TaskDraws {
  int task = 0;
  int rows = 0;                              // of the "offline" line
  std::vector<std::vector<double>> offline;  // the draws of source "offline"
  std::vector<LabelDraws> labels;            // in increasing label
};
struct Probe {
  int iteration = -1;
  std::vector<TaskDraws> tasks;  // in first-seen order
};

// trajectories.jsonl: one line per test task of the final evaluation (np_online, run 0)
struct TaskTrace {
  int task = 0;
  std::vector<double> params;
  int random_steps = 0;
  std::vector<std::vector<double>> random_context, policy_context, trajectory;  // observations
  double ret = 0;
  std::vector<double> z;
};

// profile.json: the profiling counters of the run's last `csro run` invocation
struct ProfileCounter {
  std::string name;  // "stage.train", "kernel.gemm_forward", ...
  std::int64_t calls = 0;
  double seconds = 0;  // summed over the threads that recorded it
  double mean_us = 0;  // per call (0 without calls)
  double share = 0;    // seconds / wall_seconds
};
struct RunProfile {
  bool enabled = false;  // false: made with CSRO_PROFILE=0, no counters
  double wall_seconds = 0;
  int threads = 0;
  std::string kernel_variant;
  std::vector<ProfileCounter> counters;  // in the file's order
};

struct Run {
  std::filesystem::path dir;
  // config.toml read with this build's loader (defaults for keys it lacks); empty when the run
  // directory has none
  std::optional<config::Config> config;
  Results results;
  Curves curves;
  Latents latents;
  bool has_traces = false;  // trajectories.jsonl was there
  std::vector<TaskTrace> traces;
  bool has_probe = false;  // latents.jsonl was there
  Probe probe;
  bool has_profile = false;  // profile.json was there
  RunProfile profile;
};

Results parse_results_json(std::string_view text, const std::string& file);
Curves parse_progress_csv(std::string_view text, const std::string& file);
Latents parse_eval_jsonl(std::istream& in, const std::string& file);
std::vector<TaskTrace> parse_trajectories_jsonl(std::istream& in, const std::string& file);
// The lines of the last iteration in the file (a later line for the same (task, source, label)
// replaces an earlier one). Every line: iteration, task (integers), source "offline" or "label",
// label (null for "offline", an integer for "label"), rows (an integer >= 1) and z (a non-empty
// array of draws, each a non-empty array of finite numbers, one width in the whole file); every
// task has an "offline" line. Bad input: csro::Error naming the file, the line and the key.
Probe parse_latents_jsonl(std::istream& in, const std::string& file);
// version 1; enabled (a boolean), wall_seconds (>= 0), threads (an integer >= 1), kernel_variant
// (a non-empty string) and counters: an array of {name (a non-empty string, each once), calls (an
// integer >= 0), seconds, mean_us, share (finite numbers >= 0)}. Keys it does not know are
// ignored. Bad input: csro::Error naming the file and the key ("counters[3].calls").
RunProfile parse_profile_json(std::string_view text, const std::string& file);

// Reads every file of one run directory (config.toml, trajectories.jsonl, latents.jsonl and
// profile.json are optional). latents.jsonl must be of eval.jsonl's last iteration, with an
// "offline" line for every test task of it, and of eval.jsonl's latent width.
Run load_run(const std::filesystem::path& dir);

// True when `dir` looks like a run directory: it has results.json, progress.csv, eval.jsonl or a
// config.toml written by csro (a run that has not finished counts, so it is reported as such).
bool is_run_dir(const std::filesystem::path& dir);

// The run directories named by `inputs`: an input that is a run directory stands for itself;
// any other directory is searched recursively (symlinks not followed, nothing below a run
// directory), in sorted order. Duplicates (the same directory reached twice) are dropped.
// With `unfinished`, directories the search finds without results.json (a run or sweep still
// going, a `csro collect` output) go there instead, so a sweep in progress can be reported;
// a run directory named as an input is always returned. Throws when an input does not exist or
// holds no run.
std::vector<std::filesystem::path> find_run_dirs(
    const std::vector<std::filesystem::path>& inputs,
    std::vector<std::filesystem::path>* unfinished = nullptr);

}  // namespace csro::report
