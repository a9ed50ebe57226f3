// The stages of `csro run` (claim the run directory, collect, meta-train, meta-test, write
// results.json) and of `csro collect`, for one env E and learner registration R. Every stage
// resumes: finished collection tasks are skipped (their datasets carry the config's hash) and
// training continues from checkpoints/latest.ckpt.
#pragma once

#include <chrono>
#include <cstdio>
#include <filesystem>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include "engine/collect/collect.hpp"
#include "engine/config/config.hpp"
#include "engine/core/atomic_file.hpp"
#include "engine/core/dir_lock.hpp"
#include "engine/core/error.hpp"
#include "engine/core/profile.hpp"
#include "engine/core/thread_pool.hpp"
#include "engine/data/hash.hpp"
#include "engine/dist/work_queue.hpp"
#include "engine/dist/world.hpp"
#include "engine/pipeline/meta_run.hpp"
#include "engine/pipeline/run_dir.hpp"
#include "kernels/kernels.hpp"

namespace csro::pipeline {

// profile.json: the run's profiling counters (core/profile.hpp), written just before results.json.
// Timing only, like timing.csv: results.json does not list it among the files it summarises, and
// no checkpoint holds it, so its values never reach the bytes the determinism tests pin.
template <class Run>
void write_profile_json(const fs::path& dir, const profile::Profile& prof, int threads) {
  const profile::JsonMeta meta{threads, std::string(kernels::name(kernels::active().variant)),
                               Run::stage_names()};
  write_file_atomic(dir / "profile.json", profile::to_json(prof.snapshot(), meta));
}

// results.json: what a finished run is (env, algo, seed, config hash), its final test returns per
// protocol and task, the sha256 of the files it summarises, and its wall times.
template <class E>
nlohmann::json results_json(const config::Config& cfg, const std::string& config_hash,
                            const fs::path& dir, const EvalSummary& last, double wall_seconds,
                            double collect_seconds, double train_eval_seconds) {
  const E family(collect::task_family(cfg.env));  // for the task parameters of each test task
  nlohmann::json per_task = nlohmann::json::array();
  for (const auto& ts : last.per_task) {
    const std::span<const float> params = family.task_params(ts.task);
    per_task.push_back({{"task", ts.task},
                        {"task_params", std::vector<float>(params.begin(), params.end())},
                        {"np_online", ts.by_protocol[static_cast<int>(eval::Protocol::np_online)]},
                        {"offline", ts.by_protocol[static_cast<int>(eval::Protocol::offline)]},
                        {"prior", ts.by_protocol[static_cast<int>(eval::Protocol::prior)]}});
  }
  // what this results.json summarises, so a reader (csro report) can tell they belong together
  nlohmann::json files = nlohmann::json::object();
  for (const char* name : {"progress.csv", "eval.jsonl", "trajectories.jsonl", "latents.jsonl"})
    if (fs::exists(dir / name)) files[name] = sha256_file(dir / name);
  const nlohmann::json results = {
      {"env", std::string(E::kName)},
      {"algo", cfg.algo.name},
      {"seed", cfg.util.seed},
      {"config_hash", config_hash},
      {"iteration", cfg.algo.num_iterations - 1},
      {"test_return",
       {{"np_online", last.mean[static_cast<int>(eval::Protocol::np_online)]},
        {"offline", last.mean[static_cast<int>(eval::Protocol::offline)]},
        {"prior", last.mean[static_cast<int>(eval::Protocol::prior)]}}},
      {"per_task", per_task},
      {"files", files},
      {"wall_seconds", wall_seconds},
      {"stage_seconds", {{"collect", collect_seconds}, {"train_eval", train_eval_seconds}}}};
  return results;
}

// interactive: progress bars and the final table (off for the parallel jobs of a sweep).
// reach: all_ranks when this is the whole command of an MPI job (rank 0 claims the directory and
// trains; every rank collects), this_process for one unit of a sweep.
template <class E, class R>
int run_stages(const config::Config& cfg, const std::string& file, const fs::path& dir,
               DirLock::Wait wait, dist::Reach reach, bool interactive) {
  using Run = MetaRun<E, R>;
  ThreadPool pool(cfg.util.threads);
  // every config check before anything is written or any long work starts
  collect::check_config_for<E>(cfg);
  Run::Learner::check_config(cfg, file);
  const bool profiling = profile::enabled_by_env();  // CSRO_PROFILE=0 turns the counters off
  const bool spread = reach == dist::Reach::all_ranks && dist::distributed();
  std::optional<DirLock> lock;
  const fs::path results_file = dir / "results.json";
  // rank 0 claims the directory; "finished" when results.json says the run is done
  auto claim = [&]() -> std::string {
    lock.emplace(dir, "csro run " + file + job_note(spread), wait);
    check_run_dir_owner(cfg, dir);
    // results.json is written last, so its presence means this run (check_run_dir_owner checked
    // the config) finished: report it as it is and write nothing (the directory may be read-only
    // by now). Re-running would only rewrite its wall times with those of this no-op invocation.
    if (fs::exists(results_file)) {
      const nlohmann::json results = read_results_json(results_file);
      // a results.json copied in from another run must not be reported as this config's
      const std::string expected_hash = config::hash_hex(cfg);
      const auto stored = results.find("config_hash");
      if (stored == results.end() || !stored->is_string() ||
          stored->get<std::string>() != expected_hash)
        throw Error({.file = results_file.string(),
                     .key = "config_hash",
                     .expected = fmt::format("{} (the hash of {})", expected_hash, file),
                     .found = stored == results.end() ? std::string("nothing") : stored->dump(),
                     .message = "this results.json is not of this config's run"});
      std::fprintf(stderr, "csro: run %s in %s finished before; nothing to do\n", file.c_str(),
                   dir.string().c_str());
      if (interactive) print_results_table(results, results_file, cfg.algo.num_evals);
      return "finished";
    }
    prepare_run_dir(cfg, dir);
    return "";
  };
  const std::string state = spread ? dist::decide_on_root(claim) : claim();
  if (spread) check_dir_is_shared(dir);
  if (state == "finished") return 0;
  // this invocation's counters (a resumed run's profile.json covers its last invocation only);
  // the pool's workers record into it through the jobs this thread hands them
  profile::Profile prof(profiling, pool.threads() + 1);
  const profile::Bind bound(prof);

  if (dist::is_root() || !spread)
    std::fprintf(stderr, "csro: run %s (%s, %s, seed %lld) in %s\n", file.c_str(),
                 std::string(E::kName).c_str(), cfg.algo.name.c_str(),
                 static_cast<long long>(cfg.util.seed), dir.string().c_str());
  const auto t0 = std::chrono::steady_clock::now();
  collect::Options copt;
  copt.progress = interactive;
  copt.reach = reach;
  const collect::Result collected = profile::timed(
      profile::Counter::collect, [&] { return collect::collect<E>(cfg, pool, dir, copt); });
  const auto t1 = std::chrono::steady_clock::now();
  if (spread) {
    dist::collectives_done();
    if (!dist::is_root()) return 0;  // rank 0 trains; the others wait for it in dist::Session
  }
  std::fprintf(stderr,
               "csro: collect done: %zu tasks collected, %zu found complete, %.1f s, %.1f GFLOP/s "
               "per core in updates\n",
               collected.timing.size(), collected.skipped.size(),
               std::chrono::duration<double>(t1 - t0).count(), collected.update_gflops());

  Run run(cfg, file, dir, pool);
  profile::timed(profile::Counter::load, [&] { run.load_datasets(); });
  const EvalSummary last = run.train_and_evaluate(interactive);
  const auto t2 = std::chrono::steady_clock::now();

  const nlohmann::json results = results_json<E>(cfg, run.config_hash(), dir, last,
                                                 std::chrono::duration<double>(t2 - t0).count(),
                                                 std::chrono::duration<double>(t1 - t0).count(),
                                                 std::chrono::duration<double>(t2 - t1).count());
  write_profile_json<Run>(dir, prof, pool.threads());
  write_file_atomic(results_file, results.dump(2) + "\n");
  if (interactive) print_results_table(results, results_file, cfg.algo.num_evals);
  return 0;
}

// `csro collect`: only the first stage, e.g. to share one collection between algorithms. Under
// mpirun the tasks are spread over the ranks; rank 0 claims the directory and writes the logs.
template <class E>
int collect_stage(const config::Config& cfg, const std::string& file, const fs::path& dir,
                  DirLock::Wait wait) {
  ThreadPool pool(cfg.util.threads);
  collect::check_config_for<E>(cfg);  // before anything is written
  std::optional<DirLock> lock;
  dist::decide_on_root([&] {
    lock.emplace(dir, "csro collect " + file + job_note(dist::distributed()), wait);
    check_run_dir_owner(cfg, dir);
    prepare_run_dir(cfg, dir);
    return std::string();
  });
  check_dir_is_shared(dir);
  const auto t0 = std::chrono::steady_clock::now();
  collect::Options copt;
  copt.reach = dist::Reach::all_ranks;
  const collect::Result collected = collect::collect<E>(cfg, pool, dir, copt);
  if (dist::is_root())
    std::printf(
        "collect: %zu tasks collected, %zu found complete, %.1f s, %.1f GFLOP/s per core in "
        "updates; datasets in %s\n",
        collected.timing.size(), collected.skipped.size(),
        std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count(),
        collected.update_gflops(), collect::dataset_dir(cfg, dir).string().c_str());
  return 0;
}

}  // namespace csro::pipeline
