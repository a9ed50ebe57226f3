// Offline data collection (spec 7.1): one SAC behaviour agent per task, trained on that task
// alone, whose evaluation rollouts at checkpoint labels become the task's dataset.
//
//   config::Config cfg = config::load_file("configs/point_robot.toml");
//   ThreadPool pool(cfg.util.threads);
//   collect::Result r = collect::collect<envs::PointRobot>(cfg, pool, "runs/point");
//
// Schedule per task (pytorch_sac train.py as CSRO's policy_train.py runs it):
//   * steps [0, seed_steps): uniform actions in [-1, 1]^A; after that the policy's samples;
//   * from step seed_steps on, one SAC update before every env step (on the replay so far);
//   * an evaluation at the first episode boundary at which the step counter t has reached the
//     next pending label (the first is the smallest positive multiple of eval_every that is
//     >= seed_steps); its label is S = floor(t / eval_every) * eval_every and the next pending
//     label S + eval_every. With episode lengths dividing eval_every (point robot, MuJoCo) this is
//     every multiple, and no evaluation happens at t = total_steps (the loop has ended);
//   * each evaluation runs det_eval_episodes deterministic episodes (tanh(mean)), for the log.
//     At labels in the dataset ranges (the union of data.train_epoch and data.eval_epoch, so a
//     task's file does not depend on the train/test split) it also runs sample_eval_episodes
//     stochastic ones (samples clamped to [-1, 1]), adds the sampled ones to the dataset (the
//     deterministic ones when data.sample is false) with behavior_step = S, and writes the
//     behaviour checkpoint.
//
// Outputs, in the collection directory <cdir> = data.dir, or the run directory when it is "" (a
// sweep points every (algo, seed) run at one collection this way):
//   <cdir>/datasets/task_<NN>.h5            the offline dataset
//   <cdir>/behavior/task_<NN>_step_<S>.ckpt actor and critics (SacAgent::save)
//   <cdir>/behavior/task_<NN>.csv           the task's evaluation rows (read back on resume)
//   <cdir>/collect.csv                      task,label,step,det_return,sample_return_mean
//                                           (sorted by task and label; deterministic)
//   <cdir>/collect_timing.csv               wall-clock and throughput, per task of this run
// A task's dataset is written last, so its presence marks the task done.
//
// Determinism: each task's randomness comes only from Rng streams keyed by (collect.seed, purpose,
// task) (purposes "collect.init", "collect.update", "collect.replay", "collect.explore",
// "collect.reset", "collect.eval", "collect.eval_reset"), and each agent computes on its own
// ThreadPool(1), so every file above except collect_timing.csv has the same bytes for any
// thread count. Tasks are handed out one at a time to `pool`'s threads and, with
// Options::reach = all_ranks under mpirun, to those of every rank (engine/dist/work_queue.hpp).
//
// Resume: a task whose dataset exists with this config's dataset hash (and whose task log
// exists) is skipped; a dataset written by another config is an error naming the file, never
// overwritten. The dataset hash covers [env], [collect] (collect.seed, not util.seed: the
// learner's seeds share one collection, as in the reference) and the [data] keys that
// shape what is written (sample, train_epoch, eval_epoch), not data.dir, n_trj or
// replay_buffer_size, which only the loader reads.
#pragma once

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cstdint>
#include <cstdio>
#include <exception>
#include <filesystem>
#include <limits>
#include <memory>
#include <mutex>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "engine/collect/replay_buffer.hpp"
#include "engine/config/config.hpp"
#include "engine/core/atomic_file.hpp"
#include "engine/core/dir_lock.hpp"
#include "engine/core/progress.hpp"
#include "engine/core/rng.hpp"
#include "engine/core/thread_pool.hpp"
#include "engine/data/checkpoint.hpp"
#include "engine/data/dataset.hpp"
#include "engine/dist/work_queue.hpp"
#include "engine/dist/world.hpp"
#include "engine/rl/sac_behavior.hpp"
#include "envs/env.hpp"

namespace csro::collect {

// The env's task family as [env] states it; collection, training and evaluation all build their
// env from this, so they see the same tasks.
inline envs::TaskFamily task_family(const config::EnvConfig& e) {
  return {.n_tasks = e.n_tasks,
          .randomize = e.randomize_tasks,
          .seed = static_cast<std::uint64_t>(e.task_seed)};
}

struct Options {
  bool progress = true;  // draw a Progress bar on progress_out
  std::FILE* progress_out = stderr;
  std::vector<int> tasks;  // the tasks to collect (a shard); empty = all env.n_tasks
  // all_ranks: spread the tasks over the ranks of an MPI job (collective; rank 0 writes the
  // summaries); this_process inside a unit of a larger job (a sweep's run)
  dist::Reach reach = dist::Reach::this_process;
};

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

// ---- non-template helpers (collect.cpp) -------------------------------------------------------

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
// True when the task is complete (its dataset has this hash and its log exists); false when it
// must run. Throws csro::Error naming the dataset when it exists with another hash.
bool task_done(const config::Config& cfg, const std::filesystem::path& run_dir, int task,
               const std::string& hash);
void write_task_log(const std::filesystem::path& path, std::span<const EvalRow> rows);
std::vector<EvalRow> read_task_log(const std::filesystem::path& path, int task);
// collect.csv and collect_timing.csv (atomically); a call that collected nothing rewrites neither
// when collect.csv already has these rows (every run of a sweep checks the shared collection).
void write_logs(const std::filesystem::path& run_dir, const Result& result);
// opt.tasks sorted and unique, or every task when empty; csro::Error for one out of range.
std::vector<int> requested_tasks(const config::Config& cfg, const std::vector<int>& tasks);
// "3 5 " <-> {3, 5}: the task list rank 0 hands the other ranks.
std::vector<int> parse_task_list(const std::string& text);
// A finished task's wall-clock figures as they travel from its rank to rank 0.
std::string encode_timing(const TaskTiming& t);
TaskTiming decode_timing(const std::string& text);

namespace detail {

// Env steps done over all tasks, shown by one Progress bar (thread-safe, throttled by Progress).
class StepMeter {
 public:
  StepMeter(const Options& opt, std::uint64_t total) {
    if (opt.progress && opt.progress_out) bar_.emplace("collect", total, opt.progress_out);
  }
  void add(std::uint64_t steps) {
    const std::uint64_t done = done_.fetch_add(steps) + steps;
    if (!bar_) return;
    std::lock_guard<std::mutex> lock(mutex_);
    bar_->update(done);
  }
  void finish(std::string_view note) {
    if (!bar_) return;
    std::lock_guard<std::mutex> lock(mutex_);
    bar_->finish(note);
  }

 private:
  std::optional<Progress> bar_;
  std::mutex mutex_;
  std::atomic<std::uint64_t> done_{0};
};

inline envs::UniformSource uniform_source(Rng& rng) {
  return envs::UniformSource{&rng, [](void* s) { return static_cast<Rng*>(s)->uniform(); }};
}

struct TaskOutput {
  std::vector<EvalRow> rows;
  TaskTiming timing;
};

template <envs::Env E, int H>
TaskOutput run_task(const config::Config& cfg, const std::filesystem::path& run_dir, int task,
                    const std::string& hash, std::span<const std::int64_t> labels,
                    StepMeter& meter) {
  using Clock = std::chrono::steady_clock;
  constexpr int S = E::kObsDim, A = E::kActDim;
  using Agent = rl::SacAgent<S, A, H>;
  const config::CollectConfig& c = cfg.collect;
  const auto seed = static_cast<std::uint64_t>(cfg.collect.seed);
  const auto index = static_cast<std::uint64_t>(task);
  const Clock::time_point start = Clock::now();

  E env(task_family(cfg.env));
  env.set_task(task);
  auto agent = std::make_unique<Agent>(c, seed, index);
  ReplayBuffer<S, A> replay(
      static_cast<std::size_t>(std::min<std::int64_t>(c.replay_capacity, c.total_steps)));
  Rng replay_rng(seed, "collect.replay", index), explore(seed, "collect.explore", index),
      reset_rng(seed, "collect.reset", index), eval_rng(seed, "collect.eval", index),
      eval_reset_rng(seed, "collect.eval_reset", index);

  DatasetInfo info;
  info.env_name = std::string(E::kName);
  info.task_index = task;
  const std::span<const float> params = env.task_params(task);
  info.task_params.assign(params.begin(), params.end());
  info.obs_dim = S;
  info.act_dim = A;
  info.config_hash = hash;
  DatasetBuilder builder(info);

  TaskOutput out;
  out.timing.task = task;

  // one evaluation episode; adds its transitions to `data` when given
  auto episode = [&](bool sample, DatasetBuilder* data, std::int32_t label) {
    typename E::Obs obs = env.reset(uniform_source(eval_reset_rng));
    double ret = 0.0;
    for (;;) {
      const typename E::Act a = agent->act(obs, sample, eval_rng);
      const envs::StepResult<S> r = env.step(a);
      ret += static_cast<double>(r.reward);
      if (data)
        data->add({obs.data(), static_cast<std::size_t>(S)},
                  {a.data(), static_cast<std::size_t>(A)}, r.reward,
                  {r.obs.data(), static_cast<std::size_t>(S)}, label);
      obs = r.obs;
      if (r.terminated || r.truncated) {
        if (data) data->end_trajectory(r.truncated && !r.terminated);
        return ret;
      }
    }
  };
  auto evaluate = [&](std::int64_t label, std::int64_t step) {
    const bool in_data = std::binary_search(labels.begin(), labels.end(), label);
    const auto lab = static_cast<std::int32_t>(label);
    EvalRow row;
    row.task = task;
    row.label = label;
    row.step = step;
    double sum = 0.0;
    for (int k = 0; k < c.det_eval_episodes; ++k)
      sum += episode(false, in_data && !cfg.data.sample ? &builder : nullptr, lab);
    row.det_return = c.det_eval_episodes > 0 ? sum / c.det_eval_episodes
                                             : std::numeric_limits<double>::quiet_NaN();
    row.sample_return_mean = std::numeric_limits<double>::quiet_NaN();
    if (in_data) {
      sum = 0.0;
      for (int k = 0; k < c.sample_eval_episodes; ++k)
        sum += episode(true, cfg.data.sample ? &builder : nullptr, lab);
      if (c.sample_eval_episodes > 0) row.sample_return_mean = sum / c.sample_eval_episodes;
      CheckpointWriter w(hash);
      SectionWriter meta;
      meta.put<std::int32_t>(task);
      meta.put<std::int64_t>(label);
      meta.put<std::int64_t>(step);
      w.add("behavior", meta);
      agent->save(w);
      w.write(checkpoint_path(run_dir, task, label));
    }
    out.rows.push_back(row);
    out.timing.eval_wall.emplace_back(label,
                                      std::chrono::duration<double>(Clock::now() - start).count());
  };

  // the first pending label: the smallest positive multiple of eval_every >= seed_steps
  std::int64_t pending = std::max<std::int64_t>(
      c.eval_every, (c.seed_steps + c.eval_every - 1) / c.eval_every * c.eval_every);
  typename E::Obs obs = E::Obs::Zero();
  bool done = true;
  std::int64_t reported = 0;
  constexpr std::int64_t kMeterEvery = 1000;
  for (std::int64_t step = 0; step < c.total_steps; ++step) {
    if (done) {
      if (step >= pending) {
        const std::int64_t label = step / c.eval_every * c.eval_every;
        evaluate(label, step);
        pending = label + c.eval_every;
      }
      obs = env.reset(uniform_source(reset_rng));
      done = false;
    }
    typename E::Act action;
    if (step < c.seed_steps) {
      for (int d = 0; d < A; ++d) action[d] = explore.uniform(-1.0f, 1.0f);
    } else {
      action = agent->act(obs, true, explore);
    }
    if (step >= c.seed_steps && replay.size() > 0) {
      replay.sample(replay_rng, agent->batch());
      const Clock::time_point t0 = Clock::now();
      const rl::SacUpdateStats st = agent->update(step);
      out.timing.update_seconds += std::chrono::duration<double>(Clock::now() - t0).count();
      out.timing.update_flops += agent->update_flops(st.actor_updated);
      ++out.timing.updates;
    }
    const envs::StepResult<S> r = env.step(action);
    done = r.terminated || r.truncated;
    // pytorch_sac's not_done_no_max: bootstrap through time-limit ends
    const float not_done = (r.truncated || !r.terminated) ? 1.0f : 0.0f;
    replay.add(obs.data(), action.data(), r.reward, r.obs.data(), not_done);
    obs = r.obs;
    if ((step + 1) % kMeterEvery == 0) {
      meter.add(static_cast<std::uint64_t>(step + 1 - reported));
      reported = step + 1;
    }
  }
  meter.add(static_cast<std::uint64_t>(c.total_steps - reported));
  out.timing.env_steps = c.total_steps;

  write_task_log(task_log_path(run_dir, task), out.rows);
  builder.write(dataset_path(cfg, run_dir, task));  // last: marks the task done
  out.timing.wall_seconds = std::chrono::duration<double>(Clock::now() - start).count();
  return out;
}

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
  Options quiet = opt;
  quiet.progress = false;
  StepMeter step_meter(spread ? quiet : opt, total_steps);
  StepMeter task_meter(spread && dist::is_root() ? opt : quiet, total_steps);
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
