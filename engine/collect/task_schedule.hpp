// One task's collection (spec 7.1): a SAC behaviour agent trained on that task alone, whose
// evaluation rollouts at checkpoint labels become the task's dataset.
//
// Schedule (pytorch_sac train.py as CSRO's policy_train.py runs it):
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
// Each task's randomness comes only from Rng streams keyed by (collect.seed, purpose, task)
// (purposes "collect.init", "collect.update", "collect.replay", "collect.explore",
// "collect.reset", "collect.eval", "collect.eval_reset"), and its agent computes on its own
// ThreadPool(1), so its files have the same bytes whichever thread or rank runs it.
#pragma once

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <limits>
#include <memory>
#include <mutex>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "engine/collect/logs.hpp"
#include "engine/collect/paths.hpp"
#include "engine/collect/replay_buffer.hpp"
#include "engine/config/config.hpp"
#include "engine/core/profile.hpp"
#include "engine/core/progress.hpp"
#include "engine/core/rng.hpp"
#include "engine/data/checkpoint.hpp"
#include "engine/data/dataset_builder.hpp"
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

namespace detail {

// Env steps done over all tasks, shown by one Progress bar (thread-safe, throttled by Progress).
class StepMeter {
 public:
  // out == nullptr: no bar, only the count
  StepMeter(std::FILE* out, std::uint64_t total) {
    if (out != nullptr) bar_.emplace("collect", total, out);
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
      const envs::StepResult<S> r =
          profile::timed(profile::Counter::env_step, [&] { return env.step(a); });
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
    const envs::StepResult<S> r =
        profile::timed(profile::Counter::env_step, [&] { return env.step(action); });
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

}  // namespace detail

}  // namespace csro::collect
