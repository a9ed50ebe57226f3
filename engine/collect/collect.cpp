#include "engine/collect/collect.hpp"

#include <algorithm>
#include <cerrno>
#include <cstdlib>
#include <fstream>
#include <sstream>

#include <fmt/format.h>

#include "engine/core/atomic_file.hpp"
#include "engine/core/error.hpp"
#include "engine/core/fatal.hpp"
#include "engine/core/text_file.hpp"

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

std::string task_name(int task) {
  return fmt::format("task_{:02d}", task);
}

constexpr std::string_view kLogHeader = "task,label,step,det_return,sample_return_mean\n";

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

fs::path collection_dir(const config::Config& cfg, const fs::path& run_dir) {
  return cfg.data.dir.empty() ? run_dir : fs::path(cfg.data.dir);
}

void check_data_dir(const config::Config& cfg) {
  if (cfg.data.dir.empty()) return;
  std::error_code ec;
  const fs::file_status st = fs::status(cfg.data.dir, ec);
  if (fs::exists(st) && !fs::is_directory(st)) {
    ErrorInfo e;
    e.key = "data.dir";
    e.expected = "a directory for the shared collection (or a path where one can be made)";
    e.found = "'" + cfg.data.dir + "', which is not a directory";
    throw Error(e);
  }
}

std::unique_ptr<DirLock> lock_shared_collection(const config::Config& cfg,
                                                const fs::path& run_dir) {
  if (cfg.data.dir.empty()) return nullptr;
  std::error_code ec;
  if (fs::equivalent(cfg.data.dir, run_dir, ec)) return nullptr;  // one directory, one lock
  auto lock =
      std::make_unique<DirLock>(cfg.data.dir, "csro collect into data.dir", DirLock::Wait::yes);
  for (const char* sub : {"", "behavior", "datasets"})
    remove_stale_temporaries(fs::path(cfg.data.dir) / sub);
  return lock;
}

fs::path dataset_dir(const config::Config& cfg, const fs::path& run_dir) {
  return collection_dir(cfg, run_dir) / "datasets";
}

fs::path dataset_path(const config::Config& cfg, const fs::path& run_dir, int task) {
  return dataset_dir(cfg, run_dir) / (task_name(task) + ".h5");
}

fs::path checkpoint_path(const fs::path& run_dir, int task, std::int64_t label) {
  return run_dir / "behavior" / fmt::format("{}_step_{}.ckpt", task_name(task), label);
}

fs::path task_log_path(const fs::path& run_dir, int task) {
  return run_dir / "behavior" / (task_name(task) + ".csv");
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

namespace {

// (the size first: a damaged or foreign file of another length is simply rewritten)
bool file_has_bytes(const fs::path& path, const std::string& bytes) {
  std::error_code ec;
  return fs::file_size(path, ec) == bytes.size() && !ec &&
         read_text_file(path, bytes.size(), "collect.csv") == bytes;
}

std::string row_line(const EvalRow& r) {
  return fmt::format("{},{},{},{},{}\n", r.task, r.label, r.step, r.det_return,
                     r.sample_return_mean);
}

}  // namespace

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

std::string encode_timing(const TaskTiming& t) {
  std::string s = fmt::format("{} {} {} {} {} {} {}", t.task, t.env_steps, t.updates,
                              t.wall_seconds, t.update_seconds, t.update_flops, t.eval_wall.size());
  for (const auto& [label, sec] : t.eval_wall) s += fmt::format(" {} {}", label, sec);
  return s;
}

TaskTiming decode_timing(const std::string& text) {
  TaskTiming t;
  std::istringstream in(text);
  std::size_t n = 0;
  in >> t.task >> t.env_steps >> t.updates >> t.wall_seconds >> t.update_seconds >>
      t.update_flops >> n;
  for (std::size_t i = 0; i < n && in; ++i) {
    std::int64_t label = 0;
    double sec = 0.0;
    in >> label >> sec;
    t.eval_wall.emplace_back(label, sec);
  }
  CSRO_ASSERT(!in.fail());  // encode_timing wrote it
  return t;
}

void write_task_log(const fs::path& path, std::span<const EvalRow> rows) {
  std::string text(kLogHeader);
  for (const EvalRow& r : rows) text += row_line(r);
  write_file_atomic(path, text);
}

std::vector<EvalRow> read_task_log(const fs::path& path, int task) {
  std::ifstream in(path, std::ios::binary);
  auto bad = [&](int line, const std::string& what) {
    ErrorInfo e;
    e.file = path.string();
    e.line = line;
    e.key = "task log";
    e.expected = std::string(kLogHeader.substr(0, kLogHeader.size() - 1)) + " rows of task " +
                 std::to_string(task);
    e.found = what;
    throw Error(e);
  };
  if (!in) bad(0, "no readable file");
  std::string line;
  std::vector<EvalRow> rows;
  int n = 0;
  while (std::getline(in, line)) {
    ++n;
    if (n == 1) {
      if (line + "\n" != kLogHeader) bad(n, line);
      continue;
    }
    std::stringstream ss(line);
    std::string f[5];
    for (int i = 0; i < 5; ++i)
      if (!std::getline(ss, f[i], ',')) bad(n, line);
    EvalRow r;
    char* end = nullptr;
    errno = 0;
    r.task = static_cast<int>(std::strtol(f[0].c_str(), &end, 10));
    r.label = std::strtoll(f[1].c_str(), &end, 10);
    r.step = std::strtoll(f[2].c_str(), &end, 10);
    r.det_return = std::strtod(f[3].c_str(), &end);
    r.sample_return_mean = std::strtod(f[4].c_str(), &end);
    if (errno != 0 || r.task != task || row_line(r) != line + "\n") bad(n, line);
    rows.push_back(r);
  }
  if (n == 0) bad(0, "an empty file");
  return rows;
}

void write_logs(const fs::path& run_dir, const Result& result) {
  std::string text(kLogHeader);
  for (const EvalRow& r : result.rows) text += row_line(r);
  const fs::path log = run_dir / "collect.csv";
  if (!result.timing.empty() || !file_has_bytes(log, text)) write_file_atomic(log, text);

  // wall-clock figures: not deterministic, kept apart from collect.csv; a call that collected
  // nothing keeps the figures of the one that did
  if (result.timing.empty()) return;
  std::string t =
      "task,label,wall_seconds,env_steps,updates,update_seconds,update_gflop,update_gflops,"
      "env_steps_per_second,updates_per_second\n";
  for (const TaskTiming& k : result.timing) {
    for (const auto& [label, sec] : k.eval_wall)
      t += fmt::format("{},{},{:.3f},,,,,,,\n", k.task, label, sec);
    const double gflop = k.update_flops * 1e-9;
    t += fmt::format("{},total,{:.3f},{},{},{:.3f},{:.3f},{:.3f},{:.1f},{:.1f}\n", k.task,
                     k.wall_seconds, k.env_steps, k.updates, k.update_seconds, gflop,
                     k.update_seconds > 0 ? gflop / k.update_seconds : 0.0,
                     k.wall_seconds > 0 ? k.env_steps / k.wall_seconds : 0.0,
                     k.update_seconds > 0 ? k.updates / k.update_seconds : 0.0);
  }
  t += fmt::format("all,total,{:.3f},{},{},{:.3f},{:.3f},{:.3f},{:.1f},{:.1f}\n",
                   result.wall_seconds, result.env_steps, result.updates, result.update_seconds,
                   result.update_flops * 1e-9, result.update_gflops(),
                   result.wall_seconds > 0 ? result.env_steps / result.wall_seconds : 0.0,
                   result.update_seconds > 0 ? result.updates / result.update_seconds : 0.0);
  write_file_atomic(run_dir / "collect_timing.csv", t);
}

}  // namespace csro::collect
