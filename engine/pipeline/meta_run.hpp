// Meta-training and meta-testing of one run directory: load the task datasets, train for
// algo.num_iterations, evaluate the three protocols on the test tasks after every
// algo.eval_every iterations, checkpoint, and write progress.csv, eval.jsonl and results.json.
//
// Durability: a checkpoint (checkpoints/latest.ckpt, written atomically) holds the learner's
// full state, the iteration count and the text of progress.csv and eval.jsonl so far. Resuming
// restores those files from the checkpoint, so a run killed at any moment and resumed ends with
// the same bytes as an uninterrupted one: training randomness lives in the learner's RNG streams
// (saved), and every evaluation run has its own stream keyed by (seed, iteration, task, run).
// Wall-clock figures go to timing.csv, results.json and the profiling counters (profile.json,
// core/profile.hpp: stage.load, stage.train, stage.eval, stage.checkpoint and a staged learner's
// stages are timed here) only, never into the compared files.
#pragma once

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <limits>
#include <memory>
#include <span>
#include <string>
#include <vector>

#include <fmt/format.h>

#include "engine/config/config.hpp"
#include "engine/core/atomic_file.hpp"
#include "engine/core/error.hpp"
#include "engine/core/profile.hpp"
#include "engine/core/progress.hpp"
#include "engine/core/thread_pool.hpp"
#include "engine/data/checkpoint.hpp"
#include "engine/data/dataset.hpp"
#include "engine/eval/protocols.hpp"
#include "engine/learners/env_dims.hpp"
#include "engine/learners/learner.hpp"
#include "engine/pipeline/meta_test.hpp"
#include "engine/pipeline/task_data.hpp"

namespace csro::pipeline {

namespace fs = std::filesystem;

// progress.csv: the iteration, the step count, the three protocols' mean test returns after an
// evaluation (empty otherwise), then the learner's columns averaged over the iteration's steps
template <class Learner>
std::string progress_header() {
  std::string h =
      "Epoch,Number of train steps total,Average_NpOnlineReturn_all_test_tasks,"
      "Average_OfflineReturn_all_test_tasks,Average_OnlineReturn_all_test_tasks";
  for (std::string_view c : Learner::kColumns) h += fmt::format(",{}", c);
  return h + "\n";
}

// A learner trained in stages before its steps (learners/learner.hpp)
template <class L>
concept StagedLearner = requires {
  L::kStages.size();
  L::kStageColumns.size();
  L::kProbeColumns.size();
};

// E: the env trained on; R: the learner's registration (learners/registry.hpp).
template <class E, class R>
class MetaRun {
 public:
  using D = typename learners::DimsOf<E>::type;
  using Learner = typename R::template Learner<D>;
  static_assert(learners::MetaLearner<Learner>);

  MetaRun(const config::Config& cfg, std::string config_file, fs::path run_dir, ThreadPool& pool)
      : cfg_(cfg),
        file_(std::move(config_file)),
        dir_(std::move(run_dir)),
        pool_(pool),
        hash_(config::hash_hex(cfg)),
        split_(split_tasks(cfg, file_)) {
    Learner::check_config(cfg_, file_);
  }

  // Loads every task's dataset (pipeline/task_data.hpp).
  void load_datasets() { data_ = load_task_data<E>(cfg_, dir_, split_); }

  // Trains (resuming from checkpoints/latest.ckpt when it exists) and returns the last evaluation.
  EvalSummary train_and_evaluate(bool show_progress) {
    const auto started = std::chrono::steady_clock::now();
    learner_ = make_learner();
    std::vector<const TaskBuffer*> train;
    for (const auto& b : data_.train) train.push_back(b.get());

    int iteration = 0;
    std::string progress = progress_header<Learner>(), jsonl;
    EvalSummary last;
    const fs::path ckpt = dir_ / "checkpoints" / "latest.ckpt";
    if (fs::exists(ckpt))
      profile::timed(profile::Counter::load,
                     [&] { resume(ckpt, iteration, progress, jsonl, last); });
    if constexpr (StagedLearner<Learner>)
      train_stages(ckpt, train, show_progress, progress, jsonl, last);

    const int iters = cfg_.algo.num_iterations, steps = cfg_.algo.num_train_steps_per_itr;
    Progress bar("train", static_cast<std::uint64_t>(iters) * steps,
                 show_progress ? stderr : nullptr);
    std::string timing = "iteration,train_seconds,eval_seconds\n";
    for (; iteration < iters; ++iteration) {
      const auto t0 = std::chrono::steady_clock::now();
      std::array<double, Learner::kColumns.size()> sums{};
      {
        const profile::Scope training(profile::Counter::train);
        for (int s = 0; s < steps; ++s) {
          const auto v = learner_->step(pool_, train).values();
          for (std::size_t i = 0; i < v.size(); ++i) sums[i] += v[i];
          bar.update(static_cast<std::uint64_t>(iteration) * steps + s + 1,
                     fmt::format("it {} {} {:.3g}", iteration, Learner::kColumns[0], v[0]));
        }
      }
      const auto t1 = std::chrono::steady_clock::now();
      const bool eval_now = (iteration + 1) % cfg_.algo.eval_every == 0 || iteration + 1 == iters;
      if (eval_now) {
        last = profile::timed(profile::Counter::eval, [&] { return evaluate(iteration); });
        jsonl += last.jsonl;
      }
      progress +=
          fmt::format("{},{},{},{},{}", iteration, static_cast<long long>(iteration + 1) * steps,
                      num(eval_now, last.mean_of(eval::Protocol::np_online)),
                      num(eval_now, last.mean_of(eval::Protocol::offline)),
                      num(eval_now, last.mean_of(eval::Protocol::prior)));
      for (double s : sums) progress += fmt::format(",{}", static_cast<float>(s / steps));
      progress += "\n";
      const auto t2 = std::chrono::steady_clock::now();
      timing += fmt::format("{},{:.3f},{:.3f}\n", iteration, seconds(t0, t1), seconds(t1, t2));

      write_file_atomic(dir_ / "progress.csv", progress);
      write_file_atomic(dir_ / "eval.jsonl", jsonl);
      if (!last.trajectories.empty())
        write_file_atomic(dir_ / "trajectories.jsonl", last.trajectories);
      if (!last.latents.empty()) write_file_atomic(dir_ / "latents.jsonl", last.latents);
      if ((iteration + 1) % cfg_.util.checkpoint_every == 0 || iteration + 1 == iters)
        profile::timed(profile::Counter::checkpoint,
                       [&] { checkpoint(ckpt, iteration + 1, progress, jsonl, last); });
    }
    bar.finish();
    write_file_atomic(dir_ / "timing.csv", timing);
    wall_seconds_ = seconds(started, std::chrono::steady_clock::now());
    return last;
  }

  // The learner's stages before its steps (CORRO's CVAE and InfoNCE), from the first one not yet
  // done; a checkpoint after each, so a killed run restarts the stage it was in. stages.csv logs
  // each stage's update columns averaged over windows of about 1% of its updates (empty where a
  // stage has none), and the learner's probe before the first update, after every 10th window and
  // after the last (empty on the other rows: a probe costs about one update of the stage).
  void train_stages(const fs::path& ckpt, std::span<const TaskBuffer* const> train,
                    bool show_progress, const std::string& progress, const std::string& jsonl,
                    const EvalSummary& last) {
    static_assert(Learner::kStages.size() <= profile::kLearnerStages,
                  "profile.hpp has a counter for at most kLearnerStages stages");
    constexpr std::size_t kCols = Learner::kStageColumns.size();
    if (stage_log_.empty()) {
      stage_log_ = "stage,update";
      for (std::string_view c : Learner::kStageColumns) stage_log_ += fmt::format(",{}", c);
      for (std::string_view c : Learner::kProbeColumns) stage_log_ += fmt::format(",{}", c);
      stage_log_ += "\n";
    }
    auto cell = [](float v) { return std::isnan(v) ? std::string() : fmt::format("{}", v); };
    auto log_row = [&](std::string_view name, std::int64_t update,
                       const typename Learner::StageRow& row, bool probe) {
      stage_log_ += fmt::format("{},{}", name, update);
      for (float v : row) stage_log_ += "," + cell(v);
      if (probe)
        for (float v : learner_->stage_probe(pool_, train)) stage_log_ += "," + cell(v);
      else
        stage_log_ += std::string(Learner::kProbeColumns.size(), ',');
      stage_log_ += "\n";
    };
    std::string timing = "stage,seconds\n";
    const int first_stage = stages_done_;
    for (int s = stages_done_; s < static_cast<int>(Learner::kStages.size()); ++s) {
      const std::string_view name = Learner::kStages[static_cast<std::size_t>(s)];
      const auto t0 = std::chrono::steady_clock::now();
      const std::int64_t updates = learner_->stage_updates(s, train);
      const std::int64_t window = std::max<std::int64_t>(1, updates / 100);
      Progress bar(std::string(name), static_cast<std::uint64_t>(updates),
                   show_progress ? stderr : nullptr);
      {
        const profile::Scope staged(profile::learner_stage(s));
        learner_->begin_stage(s);
        typename Learner::StageRow none;
        none.fill(std::numeric_limits<float>::quiet_NaN());
        log_row(name, 0, none, true);
        std::array<double, kCols> sum{};
        typename Learner::StageRow final_row = none;
        for (std::int64_t u = 0; u < updates; ++u) {
          const typename Learner::StageRow row = learner_->stage_step(s, pool_, train);
          for (std::size_t c = 0; c < kCols; ++c) sum[c] += row[c];
          if ((u + 1) % window == 0 || u + 1 == updates) {
            const std::int64_t n = (u + 1) % window == 0 ? window : (u + 1) % window;
            for (std::size_t c = 0; c < kCols; ++c)
              final_row[c] = static_cast<float>(sum[c] / static_cast<double>(n));
            log_row(name, u + 1, final_row, (u + 1) % (10 * window) == 0 || u + 1 == updates);
            sum = {};
            bar.update(static_cast<std::uint64_t>(u + 1), fmt::format("loss {:.3g}", final_row[0]));
          }
        }
        bar.finish();
        learner_->end_stage(s, final_row);
      }
      write_file_atomic(dir_ / "stages.csv", stage_log_);
      stages_done_ = s + 1;
      profile::timed(profile::Counter::checkpoint,
                     [&] { checkpoint(ckpt, 0, progress, jsonl, last); });
      timing += fmt::format("{},{:.3f}\n", name, seconds(t0, std::chrono::steady_clock::now()));
    }
    // wall times stay out of compared files; a resume after the last stage writes none
    if (stages_done_ > first_stage) write_file_atomic(dir_ / "stages_timing.csv", timing);
  }

  // The names of the learner's stages before its steps (none for most learners), for profile.json.
  static std::vector<std::string> stage_names() {
    std::vector<std::string> out;
    if constexpr (StagedLearner<Learner>)
      for (std::string_view s : Learner::kStages) out.emplace_back(s);
    return out;
  }

  double wall_seconds() const { return wall_seconds_; }
  const std::string& config_hash() const { return hash_; }
  const TaskSplit& split() const { return split_; }
  Learner& learner() { return *learner_; }

  // The learner of a finished run (checkpoints/latest.ckpt holding every iteration), for
  // meta-testing it elsewhere (csro compare --meta-run); training is not resumed.
  void load_trained() {
    const fs::path ckpt = dir_ / "checkpoints" / "latest.ckpt";
    if (!fs::exists(ckpt))
      throw Error({.file = ckpt.string(),
                   .expected = "the last checkpoint of a finished csro run",
                   .found = "no such file"});
    learner_ = make_learner();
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
    learner_->load_state([&](const std::string& name) { return c.section(name); }, ckpt.string());
  }

  // The three protocols on every test task (pipeline/meta_test.hpp), acted on Env: E or the same
  // robot on another backend.
  template <class Env = E>
  EvalSummary evaluate(int iteration) {
    static_assert(Env::kName == E::kName, "the learner's robot, on any backend");
    return meta_test<Env>(*learner_, pool_, cfg_, split_, data_, iteration);
  }

 private:
  static double seconds(std::chrono::steady_clock::time_point a,
                        std::chrono::steady_clock::time_point b) {
    return std::chrono::duration<double>(b - a).count();
  }
  static std::string num(bool have, float v) { return have ? fmt::format("{}", v) : std::string(); }
  // the learner as the registration configures it (FOCAL: CSRO without CLUB)
  std::unique_ptr<Learner> make_learner() const {
    return std::make_unique<Learner>(R::configure(cfg_),
                                     static_cast<std::uint64_t>(cfg_.util.seed));
  }

  void checkpoint(const fs::path& path, int iterations_done, const std::string& progress,
                  const std::string& jsonl, const EvalSummary& last) {
    CheckpointWriter w(hash_);
    SectionWriter meta;
    meta.put<std::int64_t>(iterations_done);
    w.add("meta", meta);
    learner_->save_state(
        [&](const std::string& name, const std::vector<std::byte>& bytes) { w.add(name, bytes); });
    SectionWriter files;
    files.put_string(progress);
    files.put_string(jsonl);
    w.add("files", files);
    if constexpr (StagedLearner<Learner>) {
      SectionWriter stages;
      stages.put<std::int64_t>(stages_done_);
      stages.put_string(stage_log_);
      w.add("stages", stages);
    }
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
    learner_->load_state([&](const std::string& name) { return c.section(name); }, path.string());
    auto files = c.reader("files");
    progress = files.get_string();
    jsonl = files.get_string();
    files.finish();
    if constexpr (StagedLearner<Learner>) {
      auto stages = c.reader("stages");
      stages_done_ = static_cast<int>(stages.template get<std::int64_t>());
      stage_log_ = stages.get_string();
      stages.finish();
      write_file_atomic(dir_ / "stages.csv", stage_log_);
    }
    // last_eval is empty until the first evaluation: a checkpoint after a staged learner's stage
    // or before the first of algo.eval_every iterations holds no scores
    if (!c.section("last_eval").empty()) {
      auto scores = c.reader("last_eval");
      last.per_task.resize(split_.eval.size());
      for (auto& ts : last.per_task) {
        ts.task = scores.template get<std::int32_t>();
        for (float& v : ts.by_protocol) v = scores.template get<float>();
      }
      scores.finish();
      last.average();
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
  TaskData data_;
  std::unique_ptr<Learner> learner_;
  int stages_done_ = 0;    // a staged learner's stages finished (checkpointed)
  std::string stage_log_;  // stages.csv
  double wall_seconds_ = 0;
};

}  // namespace csro::pipeline
