// Meta-training and meta-testing of one run directory: load the task datasets, train for
// algo.num_iterations, evaluate the three protocols on the test tasks after every
// algo.eval_every iterations, checkpoint, and write progress.csv, eval.jsonl and results.json.
//
// Durability: a checkpoint (checkpoints/latest.ckpt, written atomically) holds the trainer's
// full state, the iteration count and the text of progress.csv and eval.jsonl so far. Resuming
// restores those files from the checkpoint, so a run killed at any moment and resumed ends with
// the same bytes as an uninterrupted one: training randomness lives in the trainer's RNG streams
// (saved), and every evaluation run has its own stream keyed by (seed, iteration, task, run).
// Wall-clock figures go to timing.csv and results.json only, never into the compared files.
#pragma once

#include <chrono>
#include <cstdio>
#include <filesystem>
#include <memory>
#include <span>
#include <string>
#include <vector>

#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include "engine/collect/collect.hpp"
#include "engine/config/config.hpp"
#include "engine/core/atomic_file.hpp"
#include "engine/core/error.hpp"
#include "engine/core/progress.hpp"
#include "engine/core/rng.hpp"
#include "engine/core/thread_pool.hpp"
#include "engine/csro/trainer.hpp"
#include "engine/data/checkpoint.hpp"
#include "engine/data/dataset.hpp"
#include "engine/eval/protocols.hpp"
#include "envs/env.hpp"

namespace csro::pipeline {

namespace fs = std::filesystem;

struct TaskSplit {
  std::vector<int> train, eval;
};

inline TaskSplit split_tasks(const config::Config& cfg, const std::string& file) {
  TaskSplit s;
  s.train.resize(static_cast<std::size_t>(cfg.env.n_train_tasks));
  s.eval.resize(static_cast<std::size_t>(cfg.env.n_eval_tasks));
  if (!envs::interpolated_split(cfg.env.n_tasks, cfg.env.n_train_tasks, cfg.env.n_eval_tasks,
                                s.train, s.eval))
    throw Error(
        {.file = file,
         .key = "env.n_eval_tasks",
         .expected = "n_train_tasks + n_eval_tasks = n_tasks with every test task index < n_tasks",
         .found = fmt::format("{} + {} for {} tasks", cfg.env.n_train_tasks, cfg.env.n_eval_tasks,
                              cfg.env.n_tasks)});
  return s;
}

// The score of one protocol on one task: mean over runs of each run's last-episode return.
struct TaskScores {
  int task = 0;
  float by_protocol[3] = {0, 0, 0};  // indexed by eval::Protocol
};

struct EvalSummary {
  std::vector<TaskScores> per_task;
  float mean[3] = {0, 0, 0};
  std::string jsonl;         // one line per (task, protocol, run)
  std::string trajectories;  // final evaluation only: one line per test task (np_online, run 0)
};

inline std::string progress_header() {
  return "Epoch,Number of train steps total,Average_NpOnlineReturn_all_test_tasks,"
         "Average_OfflineReturn_all_test_tasks,Average_OnlineReturn_all_test_tasks,QF Loss,VF Loss,"
         "Policy Loss,Club Model Loss,Club Loss,Z Loss,Q Predictions Mean,V Predictions Mean,"
         "Log Pis Mean,Policy mu Mean,Policy log std Mean,Z abs Mean\n";
}

template <class E, class D>
class MetaRun {
 public:
  using Trainer = meta::Trainer<D>;

  MetaRun(const config::Config& cfg, std::string config_file, fs::path run_dir, ThreadPool& pool)
      : cfg_(cfg),
        file_(std::move(config_file)),
        dir_(std::move(run_dir)),
        pool_(pool),
        hash_(config::hash_hex(cfg)),
        split_(split_tasks(cfg, file_)) {
    Trainer::check_config(cfg_, file_);
  }

  // Loads every task's dataset (train and test), validating widths, env and the hash of the
  // config that collected it.
  void load_datasets() {
    const std::string data_hash = collect::dataset_hash(cfg_);
    const DatasetExpect expect{E::kObsDim, E::kActDim, data_hash, E::kName,
                               static_cast<std::size_t>(cfg_.data.replay_buffer_size)};
    auto load = [&](int task, const std::vector<std::int64_t>& range) {
      const fs::path path = collect::dataset_path(cfg_, dir_, task);
      return select_trajectories(load_dataset(path, expect), range, cfg_.data.n_trj, path.string());
    };
    for (int t : split_.train) train_.push_back(load(t, cfg_.data.train_epoch));
    for (int t : split_.eval) eval_.push_back(load(t, cfg_.data.eval_epoch));
  }

  // The transitions the reference loader reads (spec 7.2): labels in range(start, stop, step) and
  // the first n_trj trajectories of each label.
  static std::unique_ptr<TaskBuffer> select_trajectories(const TaskBuffer& all,
                                                         const std::vector<std::int64_t>& range,
                                                         int n_trj, const std::string& origin) {
    const TransitionArrays a = all.arrays();
    const std::size_t S = all.obs_dim(), A = all.act_dim();
    std::vector<float> obs, act, rew, next;
    std::vector<std::uint8_t> term, tout;
    std::vector<std::int32_t> step;
    std::vector<std::pair<std::int64_t, int>> seen;  // (label, trajectories kept)
    std::size_t begin = 0;
    for (std::size_t i = 0; i < all.size(); ++i) {
      if (!a.terminals[i]) continue;
      const std::int64_t label = a.behavior_step[i];
      const bool in_range =
          label >= range[0] && label < range[1] && (label - range[0]) % range[2] == 0;
      auto it =
          std::find_if(seen.begin(), seen.end(), [&](const auto& p) { return p.first == label; });
      if (it == seen.end()) it = seen.insert(seen.end(), {label, 0});
      if (in_range && it->second < n_trj) {
        ++it->second;
        obs.insert(obs.end(), a.observations.begin() + static_cast<std::ptrdiff_t>(begin * S),
                   a.observations.begin() + static_cast<std::ptrdiff_t>((i + 1) * S));
        act.insert(act.end(), a.actions.begin() + static_cast<std::ptrdiff_t>(begin * A),
                   a.actions.begin() + static_cast<std::ptrdiff_t>((i + 1) * A));
        next.insert(next.end(),
                    a.next_observations.begin() + static_cast<std::ptrdiff_t>(begin * S),
                    a.next_observations.begin() + static_cast<std::ptrdiff_t>((i + 1) * S));
        rew.insert(rew.end(), a.rewards.begin() + static_cast<std::ptrdiff_t>(begin),
                   a.rewards.begin() + static_cast<std::ptrdiff_t>(i + 1));
        term.insert(term.end(), a.terminals.begin() + static_cast<std::ptrdiff_t>(begin),
                    a.terminals.begin() + static_cast<std::ptrdiff_t>(i + 1));
        tout.insert(tout.end(), a.timeouts.begin() + static_cast<std::ptrdiff_t>(begin),
                    a.timeouts.begin() + static_cast<std::ptrdiff_t>(i + 1));
        step.insert(step.end(), a.behavior_step.begin() + static_cast<std::ptrdiff_t>(begin),
                    a.behavior_step.begin() + static_cast<std::ptrdiff_t>(i + 1));
      }
      begin = i + 1;
    }
    if (rew.empty())
      throw Error({.file = origin,
                   .key = "behavior_step",
                   .expected = fmt::format("trajectories with labels in range({}, {}, {})",
                                           range[0], range[1], range[2]),
                   .found = "none"});
    return std::make_unique<TaskBuffer>(
        all.info(), TransitionArrays{obs, act, rew, next, term, tout, step}, origin);
  }

  // Trains (resuming from checkpoints/latest.ckpt when it exists) and returns the last evaluation.
  EvalSummary train_and_evaluate(bool show_progress) {
    const auto started = std::chrono::steady_clock::now();
    trainer_ = std::make_unique<Trainer>(cfg_, static_cast<std::uint64_t>(cfg_.util.seed));
    std::vector<const TaskBuffer*> train;
    for (const auto& b : train_) train.push_back(b.get());

    int iteration = 0;
    std::string progress = progress_header(), jsonl;
    EvalSummary last;
    const fs::path ckpt = dir_ / "checkpoints" / "latest.ckpt";
    if (fs::exists(ckpt)) resume(ckpt, iteration, progress, jsonl, last);

    const int iters = cfg_.algo.num_iterations, steps = cfg_.algo.num_train_steps_per_itr;
    Progress bar("train", static_cast<std::uint64_t>(iters) * steps,
                 show_progress ? stderr : nullptr);
    std::string timing = "iteration,train_seconds,eval_seconds\n";
    for (; iteration < iters; ++iteration) {
      const auto t0 = std::chrono::steady_clock::now();
      double sums[12] = {};
      for (int s = 0; s < steps; ++s) {
        const meta::StepStats st = trainer_->step(pool_, train);
        const float v[12] = {st.qf_loss,     st.vf_loss,     st.policy_loss,    st.vd_loss,
                             st.club_loss,   st.z_loss,      st.q_mean,         st.v_mean,
                             st.log_pi_mean, st.policy_mean, st.policy_log_std, st.z_mean_abs};
        for (int i = 0; i < 12; ++i) sums[i] += v[i];
        bar.update(static_cast<std::uint64_t>(iteration) * steps + s + 1,
                   fmt::format("it {} qf {:.3g}", iteration, st.qf_loss));
      }
      const auto t1 = std::chrono::steady_clock::now();
      const bool eval_now = (iteration + 1) % cfg_.algo.eval_every == 0 || iteration + 1 == iters;
      if (eval_now) {
        last = evaluate(iteration);
        jsonl += last.jsonl;
      }
      progress += fmt::format(
          "{},{},{},{},{}", iteration, static_cast<long long>(iteration + 1) * steps,
          num(eval_now, last.mean[2]), num(eval_now, last.mean[1]), num(eval_now, last.mean[0]));
      for (double s : sums) progress += fmt::format(",{}", static_cast<float>(s / steps));
      progress += "\n";
      const auto t2 = std::chrono::steady_clock::now();
      timing += fmt::format("{},{:.3f},{:.3f}\n", iteration, seconds(t0, t1), seconds(t1, t2));

      write_file_atomic(dir_ / "progress.csv", progress);
      write_file_atomic(dir_ / "eval.jsonl", jsonl);
      if (!last.trajectories.empty())
        write_file_atomic(dir_ / "trajectories.jsonl", last.trajectories);
      if ((iteration + 1) % cfg_.util.checkpoint_every == 0 || iteration + 1 == iters)
        checkpoint(ckpt, iteration + 1, progress, jsonl, last);
    }
    bar.finish();
    write_file_atomic(dir_ / "timing.csv", timing);
    wall_seconds_ = seconds(started, std::chrono::steady_clock::now());
    return last;
  }

  double wall_seconds() const { return wall_seconds_; }
  const std::string& config_hash() const { return hash_; }
  const TaskSplit& split() const { return split_; }
  Trainer& trainer() { return *trainer_; }

  // The learner of a finished run (checkpoints/latest.ckpt holding every iteration), for
  // meta-testing it elsewhere (csro compare --meta-run); training is not resumed.
  void load_trained() {
    const fs::path ckpt = dir_ / "checkpoints" / "latest.ckpt";
    if (!fs::exists(ckpt))
      throw Error({.file = ckpt.string(),
                   .expected = "the last checkpoint of a finished csro run",
                   .found = "no such file"});
    trainer_ = std::make_unique<Trainer>(cfg_, static_cast<std::uint64_t>(cfg_.util.seed));
    const Checkpoint c = Checkpoint::read(ckpt, hash_);
    c.require({"meta"});
    auto meta = c.reader("meta");
    const auto done = meta.template get<std::int64_t>();
    meta.finish();
    if (done != cfg_.algo.num_iterations)
      throw Error({.file = ckpt.string(),
                   .key = "algo.num_iterations",
                   .expected = fmt::format("all {} iterations trained", cfg_.algo.num_iterations),
                   .found = fmt::format("{} (finish the run with csro run first)", done)});
    trainer_->load_state([&](const std::string& name) { return c.section(name); }, ckpt.string());
  }

  // The three protocols on every test task, cfg.algo.num_evals runs each. Env is the robot the
  // learner acts on: E itself, or the same robot on another physics backend (same sizes), which
  // then gets the same evaluation seeds.
  template <class Env = E>
  EvalSummary evaluate(int iteration) {
    static_assert(Env::kName == E::kName, "the learner's robot, on any backend");
    EvalSummary out;
    Env env(collect::task_family(cfg_.env));  // the same task family the datasets were collected on
    eval::Evaluator<Env, Trainer> ev(*trainer_, pool_, D::kNextObs);
    const int tr = cfg_.algo.np_random_steps;
    const eval::Schedule sched{cfg_.algo.num_steps_per_eval, cfg_.algo.num_exp_traj_eval, tr};
    // the final evaluation keeps what np_online saw, for the context/trajectory plots
    const bool trace = iteration + 1 == cfg_.algo.num_iterations;
    eval::Trace seen;
    for (std::size_t i = 0; i < split_.eval.size(); ++i) {
      TaskScores ts;
      ts.task = split_.eval[i];
      for (eval::Protocol p : eval::kProtocols) {
        double sum = 0;
        for (int run = 0; run < cfg_.algo.num_evals; ++run) {
          const std::uint64_t index =
              (static_cast<std::uint64_t>(iteration) * 4096 + static_cast<std::uint64_t>(ts.task)) *
                  64 +
              static_cast<std::uint64_t>(run);
          Rng rng(static_cast<std::uint64_t>(cfg_.util.seed),
                  fmt::format("eval.{}", eval::protocol_name(p)), index);
          const bool traced = trace && p == eval::Protocol::np_online && run == 0;
          const eval::RunResult r =
              ev.run(env, ts.task, p, sched, rng, eval_[i].get(), traced ? &seen : nullptr);
          sum += r.score();
          out.jsonl += jsonl_line(iteration, ts.task, p, run, r);
          if (traced)
            out.trajectories += trajectory_line(env, ts.task, sched.random_steps, r, seen);
        }
        ts.by_protocol[static_cast<int>(p)] = static_cast<float>(sum / cfg_.algo.num_evals);
      }
      out.per_task.push_back(ts);
    }
    for (int p = 0; p < 3; ++p) {
      double s = 0;
      for (const auto& ts : out.per_task) s += ts.by_protocol[p];
      out.mean[p] = static_cast<float>(s / static_cast<double>(out.per_task.size()));
    }
    return out;
  }

 private:
  static double seconds(std::chrono::steady_clock::time_point a,
                        std::chrono::steady_clock::time_point b) {
    return std::chrono::duration<double>(b - a).count();
  }
  static std::string num(bool have, float v) { return have ? fmt::format("{}", v) : std::string(); }

  static std::string jsonl_line(int iteration, int task, eval::Protocol p, int run,
                                const eval::RunResult& r) {
    nlohmann::json j;
    j["iteration"] = iteration;
    j["task"] = task;
    j["protocol"] = eval::protocol_name(p);
    j["run"] = run;
    j["score"] = r.score();
    nlohmann::json eps = nlohmann::json::array();
    for (const auto& ep : r.episodes)
      eps.push_back({{"return", ep.ret}, {"length", ep.length}, {"z", ep.z}});
    j["episodes"] = std::move(eps);
    return j.dump() + "\n";
  }

  template <class Env>
  static std::string trajectory_line(const Env& env, int task, int random_steps,
                                     const eval::RunResult& r, const eval::Trace& seen) {
    auto rows = [](const std::vector<float>& flat) {
      nlohmann::json out = nlohmann::json::array();
      for (std::size_t i = 0; i + E::kObsDim <= flat.size(); i += E::kObsDim)
        out.push_back(
            std::vector<float>(flat.begin() + static_cast<std::ptrdiff_t>(i),
                               flat.begin() + static_cast<std::ptrdiff_t>(i + E::kObsDim)));
      return out;
    };
    const std::span<const float> params = env.task_params(task);
    nlohmann::json j;
    j["task"] = task;
    j["task_params"] = std::vector<float>(params.begin(), params.end());
    j["random_steps"] = random_steps;
    j["random_context"] = rows(seen.random_obs);
    j["policy_context"] = rows(seen.policy_obs);
    j["trajectory"] = rows(seen.eval_obs);
    j["return"] = r.score();
    j["z"] = r.episodes.empty() ? std::vector<float>{} : r.episodes.back().z;
    return j.dump() + "\n";
  }

  void checkpoint(const fs::path& path, int iterations_done, const std::string& progress,
                  const std::string& jsonl, const EvalSummary& last) {
    CheckpointWriter w(hash_);
    SectionWriter meta;
    meta.put<std::int64_t>(iterations_done);
    w.add("meta", meta);
    trainer_->save_state(
        [&](const std::string& name, const std::vector<std::byte>& bytes) { w.add(name, bytes); });
    SectionWriter files;
    files.put_string(progress);
    files.put_string(jsonl);
    w.add("files", files);
    SectionWriter scores;
    for (const auto& ts : last.per_task) {
      scores.put<std::int32_t>(ts.task);
      for (float v : ts.by_protocol) scores.put(v);
    }
    w.add("last_eval", scores);
    fs::create_directories(path.parent_path());
    w.write(path);
  }

  void resume(const fs::path& path, int& iteration, std::string& progress, std::string& jsonl,
              EvalSummary& last) {
    const Checkpoint c = Checkpoint::read(path, hash_);
    c.require({"meta", "files", "last_eval"});
    auto meta = c.reader("meta");
    iteration = static_cast<int>(meta.template get<std::int64_t>());
    meta.finish();
    trainer_->load_state([&](const std::string& name) { return c.section(name); }, path.string());
    auto files = c.reader("files");
    progress = files.get_string();
    jsonl = files.get_string();
    files.finish();
    auto scores = c.reader("last_eval");
    last.per_task.resize(split_.eval.size());
    for (auto& ts : last.per_task) {
      ts.task = scores.template get<std::int32_t>();
      for (float& v : ts.by_protocol) v = scores.template get<float>();
    }
    scores.finish();
    for (int p = 0; p < 3; ++p) {
      double s = 0;
      for (const auto& ts : last.per_task) s += ts.by_protocol[p];
      last.mean[p] = last.per_task.empty()
                         ? 0.0f
                         : static_cast<float>(s / static_cast<double>(last.per_task.size()));
    }
    // the files as they were at the checkpoint (a kill may have left newer rows behind)
    write_file_atomic(dir_ / "progress.csv", progress);
    write_file_atomic(dir_ / "eval.jsonl", jsonl);
  }

  config::Config cfg_;
  std::string file_;
  fs::path dir_;
  ThreadPool& pool_;
  std::string hash_;
  TaskSplit split_;
  std::vector<std::unique_ptr<TaskBuffer>> train_, eval_;
  std::unique_ptr<Trainer> trainer_;
  double wall_seconds_ = 0;
};

}  // namespace csro::pipeline
