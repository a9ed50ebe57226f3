// `csro run CONFIG`: collect the offline datasets, meta-train, meta-test, and write the results.
// Every stage resumes: finished collection tasks are skipped (their datasets carry the config's
// hash) and training continues from checkpoints/latest.ckpt.
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <optional>
#include <span>
#include <sstream>
#include <string>
#include <vector>

#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include "engine/app/commands.hpp"
#include "engine/app/learner_dims.hpp"
#include "engine/collect/collect.hpp"
#include "engine/core/atomic_file.hpp"
#include "engine/core/dir_lock.hpp"
#include "engine/core/error.hpp"
#include "engine/core/json_text.hpp"
#include "engine/core/text_file.hpp"
#include "engine/data/hash.hpp"
#include "engine/dist/work_queue.hpp"
#include "engine/dist/world.hpp"
#include "engine/pipeline/meta_run.hpp"
#include "envs/registry.hpp"

namespace csro::app {
namespace {

namespace fs = std::filesystem;

// What a lock holder adds to its line in an MPI job, so a refused second process sees it.
std::string job_note(bool spread) {
  return spread ? fmt::format(" (rank 0 of an MPI job of {} ranks)", dist::world().size)
                : std::string();
}

// A run directory belongs to one config: refuse to mix outputs of two. Only reads.
void check_run_dir_owner(const config::Config& cfg, const fs::path& dir) {
  const fs::path existing = dir / "config.toml";
  if (fs::exists(existing)) {
    std::ifstream in(existing);
    std::string first;
    std::getline(in, first);
    const std::string hash = config::hash_hex(cfg);
    if (first.find(hash) == std::string::npos)
      throw Error({.file = existing.string(),
                   .expected = "config hash " + hash,
                   .found = first + " (use another --out)",
                   .message = "this run directory holds a run of another config"});
  }
}

// Before a run (or collection) starts writing into its directory; the caller holds its DirLock.
void prepare_run_dir(const config::Config& cfg, const fs::path& dir) {
  config::write_resolved(cfg, dir);
  // a killed run may have left half-written temporaries; their complete versions get rewritten
  for (const char* sub : {"", "checkpoints"}) remove_stale_temporaries(dir / sub);
  // a shared collection (data.dir) is cleaned by collect() under that directory's own lock
  if (cfg.data.dir.empty())
    for (const char* sub : {"", "behavior", "datasets"}) remove_stale_temporaries(dir / sub);
}

// The final table of a run, from its results.json (the one place a finished run is described).
// results.json is small; the cap and the depth limit only guard against a damaged one
nlohmann::json read_results_json(const fs::path& path) {
  return parse_json(read_text_file(path, 64u << 20, "the results.json of a finished csro run"),
                    path.string());
}

void print_results_table(const nlohmann::json& r, const fs::path& results_file, int num_evals) try {
  std::printf("\n%s / %s / seed %lld  (test tasks, last iteration, mean of %d runs each)\n",
              r.at("env").get<std::string>().c_str(), r.at("algo").get<std::string>().c_str(),
              r.at("seed").get<long long>(), num_evals);
  std::printf("%6s %12s %12s %12s\n", "task", "np_online", "offline", "prior");
  for (const auto& t : r.at("per_task"))
    std::printf("%6d %12.3f %12.3f %12.3f\n", t.at("task").get<int>(),
                t.at("np_online").get<double>(), t.at("offline").get<double>(),
                t.at("prior").get<double>());
  const auto& mean = r.at("test_return");
  std::printf("%6s %12.3f %12.3f %12.3f\n", "mean", mean.at("np_online").get<double>(),
              mean.at("offline").get<double>(), mean.at("prior").get<double>());
  const auto& stage = r.at("stage_seconds");
  std::printf("wall %.1f s (collect %.1f s, train+eval %.1f s); results in %s\n",
              r.at("wall_seconds").get<double>(), stage.at("collect").get<double>(),
              stage.at("train_eval").get<double>(), results_file.string().c_str());
} catch (const nlohmann::json::exception& e) {
  throw Error({.file = results_file.string(),
               .expected = "the results.json that csro run writes",
               .message = fmt::format("a key is missing or of the wrong type ({})", e.what())});
}

// In an MPI job every rank must see rank 0's directory (a shared filesystem): each compares the
// lock file rank 0 has just written with what rank 0 read back from it.
void check_dir_is_shared(const fs::path& dir) {
  if (!dist::distributed()) return;
  const fs::path lock_file = dir / DirLock::kFileName;
  // a lock file holds one line: pid and command
  auto read = [&] {
    return fs::exists(lock_file) ? read_text_file(lock_file, 64u << 10, "a csro lock file")
                                 : std::string();
  };
  const std::string on_root = dist::broadcast(dist::is_root() ? read() : std::string());
  dist::check_on_every_rank([&] {
    if (read() != on_root)
      throw Error({.file = lock_file.string(),
                   .expected = "the lock file rank 0 wrote (the output directory on a filesystem "
                               "every rank shares)",
                   .found = fmt::format("another file or none on rank {}", dist::world().rank),
                   .message = "this rank does not see rank 0's output directory; see README \"More "
                              "than one machine\"",
                   .exit_code = 1});
  });
}

// interactive: progress bars and the final table (off for the parallel jobs of a sweep).
// reach: all_ranks when this is the whole command of an MPI job (rank 0 claims the directory and
// trains; every rank collects), this_process for one unit of a sweep.
template <class E>
int run_pipeline(const config::Config& cfg, const std::string& file, const fs::path& dir,
                 DirLock::Wait wait, dist::Reach reach, bool interactive = true) {
  using D = typename LearnerDims<E>::type;
  ThreadPool pool(cfg.util.threads);
  // every config check before anything is written or any long work starts
  collect::check_config_for<E>(cfg);
  meta::Trainer<D>::check_config(cfg, file);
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

  if (dist::is_root() || !spread)
    std::fprintf(stderr, "csro: run %s (%s, %s, seed %lld) in %s\n", file.c_str(),
                 std::string(E::kName).c_str(), cfg.algo.name.c_str(),
                 static_cast<long long>(cfg.util.seed), dir.string().c_str());
  const auto t0 = std::chrono::steady_clock::now();
  collect::Options copt;
  copt.progress = interactive;
  copt.reach = reach;
  const collect::Result collected = collect::collect<E>(cfg, pool, dir, copt);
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

  pipeline::MetaRun<E, D> run(cfg, file, dir, pool);
  run.load_datasets();
  const pipeline::EvalSummary last = run.train_and_evaluate(interactive);
  const auto t2 = std::chrono::steady_clock::now();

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
  const double wall = std::chrono::duration<double>(t2 - t0).count();
  // what this results.json summarises, so a reader (csro report) can tell they belong together
  nlohmann::json files = nlohmann::json::object();
  for (const char* name : {"progress.csv", "eval.jsonl", "trajectories.jsonl"})
    if (fs::exists(dir / name)) files[name] = sha256_file(dir / name);
  nlohmann::json results = {{"env", std::string(E::kName)},
                            {"algo", cfg.algo.name},
                            {"seed", cfg.util.seed},
                            {"config_hash", run.config_hash()},
                            {"iteration", cfg.algo.num_iterations - 1},
                            {"test_return",
                             {{"np_online", last.mean[static_cast<int>(eval::Protocol::np_online)]},
                              {"offline", last.mean[static_cast<int>(eval::Protocol::offline)]},
                              {"prior", last.mean[static_cast<int>(eval::Protocol::prior)]}}},
                            {"per_task", per_task},
                            {"files", files},
                            {"wall_seconds", wall},
                            {"stage_seconds",
                             {{"collect", std::chrono::duration<double>(t1 - t0).count()},
                              {"train_eval", std::chrono::duration<double>(t2 - t1).count()}}}};
  write_file_atomic(results_file, results.dump(2) + "\n");
  if (interactive) print_results_table(results, results_file, cfg.algo.num_evals);
  return 0;
}

// --out names the run directory itself; otherwise each (config, algo, seed) gets its own folder
// under util.out_dir.
fs::path run_dir_of(const Globals& globals, const config::Config& cfg, const std::string& file) {
  const bool out_given = globals.out_opt != nullptr && globals.out_opt->count() > 0;
  return out_given ? fs::path(cfg.util.out_dir)
                   : fs::path(cfg.util.out_dir) / fmt::format("{}-{}-seed{}",
                                                              fs::path(file).stem().string(),
                                                              cfg.algo.name, cfg.util.seed);
}

template <class F>
void visit_env(const config::Config& cfg, const std::string& file, F&& f) {
  if (envs::find_env(cfg.env.name) == nullptr)
    throw Error({.file = file,
                 .key = "env.name",
                 .expected = envs::known_env_names(),
                 .found = cfg.env.name});
  if (!envs::visit(cfg.env.name, cfg.env.backend, f))
    throw Error({.file = file,
                 .key = "env.backend",
                 .expected = "one of " + envs::known_backends(cfg.env.name) + " for " +
                             cfg.env.name + (CSRO_HAVE_MUJOCO ? "" : " (this build has no MuJoCo)"),
                 .found = "\"" + cfg.env.backend + "\""});
}

// `csro collect`: only the first stage, e.g. to share one collection between algorithms. Under
// mpirun the tasks are spread over the ranks; rank 0 claims the directory and writes the logs.
template <class E>
int collect_only(const config::Config& cfg, const std::string& file, const fs::path& dir,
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

// "0-7", "0,3,5" or "2" -> the seeds; throws a usage error naming --seeds.
std::vector<std::int64_t> parse_seeds(const std::string& text) {
  std::vector<std::int64_t> out;
  auto bad = [&] {
    return Error({.key = "--seeds",
                  .expected = "a seed, a range A-B (A <= B) or a comma list, e.g. 0-7 or 0,2,5",
                  .found = text});
  };
  std::stringstream parts(text);
  std::string part;
  while (std::getline(parts, part, ',')) {
    long long a = 0, b = 0;
    char dash = 0, rest = 0;
    const int n = std::sscanf(part.c_str(), "%lld%c%lld%c", &a, &dash, &b, &rest);
    if (n == 1 && a >= 0)
      out.push_back(a);
    else if (n == 3 && dash == '-' && a >= 0 && a <= b && b - a < 10'000)
      for (long long v = a; v <= b; ++v) out.push_back(v);
    else
      throw bad();
  }
  if (out.empty()) throw bad();
  return out;
}

std::vector<std::string> parse_algos(const std::string& text) {
  std::vector<std::string> out;
  std::stringstream parts(text);
  std::string part;
  while (std::getline(parts, part, ','))
    if (!part.empty()) out.push_back(part);
  if (out.empty())
    throw Error(
        {.key = "--algos", .expected = "a comma list of csro, focal, offpearl", .found = text});
  return out;
}

struct SweepPair {
  config::Config cfg;
  fs::path dir;
};

// `csro sweep`: one collection in <root>/collect shared by every (algo, seed) run in
// <root>/<stem>-<algo>-seed<S>. A run's bytes do not depend on its thread count or its data.dir
// (neither is in the config hash), so each equals `csro run CONFIG --seed S --set algo.name=A`.
// `configs` holds each run's config as `csro run` would resolve it (algo-major, seed-minor).
template <class E>
int sweep(std::vector<config::Config> configs, const std::string& file, const fs::path& root,
          const std::vector<std::string>& algos, const std::vector<std::int64_t>& seeds, int jobs,
          DirLock::Wait wait) {
  using D = typename LearnerDims<E>::type;
  const std::string stem = fs::path(file).stem().string();
  const fs::path cdir = root / "collect";
  const int threads = configs.front().util.threads;
  const int per_job = std::max(1, threads / jobs);
  std::vector<SweepPair> pairs;
  for (config::Config& c : configs) {
    collect::check_config_for<E>(c);  // every check before anything is written
    meta::Trainer<D>::check_config(c, file);
    c.util.threads = per_job;
    c.data.dir = cdir.string();
    const fs::path dir = root / fmt::format("{}-{}-seed{}", stem, c.algo.name, c.util.seed);
    pairs.push_back({std::move(c), dir});
  }

  const bool spread = dist::distributed();
  if (dist::is_root())
    std::fprintf(stderr,
                 "csro: sweep %s: %zu runs (%zu algos x %zu seeds), %d at a time with %d threads "
                 "each%s, in %s\n",
                 file.c_str(), pairs.size(), algos.size(), seeds.size(), jobs, per_job,
                 spread ? fmt::format(" on each of {} ranks", dist::world().size).c_str() : "",
                 root.string().c_str());
  const auto t0 = std::chrono::steady_clock::now();
  std::optional<DirLock> root_lock;
  dist::decide_on_root([&] {
    root_lock.emplace(root, "csro sweep " + file + job_note(spread), wait);
    return std::string();
  });
  check_dir_is_shared(root);
  {
    ThreadPool pool(threads);  // collect() locks and cleans the shared collection itself
    collect::Options copt;
    copt.reach = dist::Reach::all_ranks;
    const collect::Result c = collect::collect<E>(pairs.front().cfg, pool, root, copt);
    if (dist::is_root())
      std::fprintf(stderr,
                   "csro: sweep collect done: %zu tasks collected, %zu found complete, %.1f s\n",
                   c.timing.size(), c.skipped.size(),
                   std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count());
  }

  // the runs, `jobs` at a time on each rank, handed out by rank 0; the first error stops the
  // handing out (run_units)
  const auto t1 = std::chrono::steady_clock::now();
  const dist::Job job{
      .units = pairs.size(),
      .work =
          [&](std::size_t i) {
            run_pipeline<E>(pairs[i].cfg, file, pairs[i].dir, wait, dist::Reach::this_process,
                            jobs == 1 && !spread);
            return std::string();
          },
      .name =
          [&](std::size_t i) {
            return fmt::format("{} seed {}", pairs[i].cfg.algo.name, pairs[i].cfg.util.seed);
          },
      .on_done =
          [&](const dist::UnitRecord& r, std::size_t done) {
            const double spent =
                std::chrono::duration<double>(std::chrono::steady_clock::now() - t1).count();
            std::fprintf(
                stderr, "csro: sweep %zu/%zu runs done (%s seed %lld%s), %.0f s, eta %.0f s\n",
                done, pairs.size(), pairs[r.unit].cfg.algo.name.c_str(),
                static_cast<long long>(pairs[r.unit].cfg.util.seed),
                spread ? fmt::format(" on rank {}", r.rank).c_str() : "", spent,
                spent / static_cast<double>(done) * static_cast<double>(pairs.size() - done));
          }};
  ThreadPool job_pool(jobs);
  const std::vector<dist::UnitRecord> records =
      dist::run_units(job, job_pool, dist::Reach::all_ranks);
  dist::collectives_done();
  if (!dist::is_root()) return 0;
  if (spread) write_file_atomic(root / "mpi_assignment.csv", dist::assignment_csv(job, records));

  // sweep.csv and the table: final test return per run, then mean and std over seeds per algo
  std::string csv = "algo,seed,np_online,offline,prior,wall_seconds\n";
  std::printf("\n%s: final test return over %zu seeds (mean +- std, std over seeds with n-1)\n",
              stem.c_str(), seeds.size());
  std::printf("%-10s %20s %20s %20s\n", "algo", "np_online", "offline", "prior");
  for (const std::string& algo : algos) {
    std::vector<double> v[3];
    for (const SweepPair& p : pairs) {
      if (p.cfg.algo.name != algo) continue;
      const nlohmann::json r = read_results_json(p.dir / "results.json");
      const auto& tr = r.at("test_return");
      const double np = tr.at("np_online"), off = tr.at("offline"), pr = tr.at("prior");
      v[0].push_back(np);
      v[1].push_back(off);
      v[2].push_back(pr);
      csv += fmt::format("{},{},{},{},{},{:.1f}\n", algo, p.cfg.util.seed, np, off, pr,
                         r.at("wall_seconds").get<double>());
    }
    std::string cells[3];
    for (int k = 0; k < 3; ++k) {
      double mean = 0, var = 0;
      for (double x : v[k]) mean += x;
      mean /= static_cast<double>(v[k].size());
      for (double x : v[k]) var += (x - mean) * (x - mean);
      const double sd =
          v[k].size() > 1 ? std::sqrt(var / static_cast<double>(v[k].size() - 1)) : 0.0;
      cells[k] = fmt::format("{:.2f} +- {:.2f}", mean, sd);
    }
    std::printf("%-10s %20s %20s %20s\n", algo.c_str(), cells[0].c_str(), cells[1].c_str(),
                cells[2].c_str());
  }
  write_file_atomic(root / "sweep.csv", csv);
  std::printf("wall %.1f s; per run results in %s/*/results.json, summary in %s\n",
              std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count(),
              root.string().c_str(), (root / "sweep.csv").string().c_str());
  return 0;
}

}  // namespace

void check_runnable(const config::Config& cfg, const std::string& file) {
  visit_env(cfg, file, [&]<class E>(std::type_identity<E>) {
    collect::check_config_for<E>(cfg);
    meta::Trainer<typename LearnerDims<E>::type>::check_config(cfg, file);
  });
}

namespace {
// The config of a pipeline command, every check made on every rank before anything is written
// (in an MPI job one error is printed, by the lowest rank that has it).
config::Config resolve_and_check(const Globals& globals, const std::string& file) {
  config::Config cfg;
  dist::check_on_every_rank([&] {
    cfg = globals.resolve_config(file);
    check_runnable(cfg, file);
  });
  return cfg;
}
}  // namespace

// Registers `run`, `collect` and `sweep` (the pipeline commands share the run-directory rules).
void add_run_command(CLI::App& root, Globals& globals, std::vector<Command>& out) {
  auto* cmd = root.add_subcommand(
      "run", "collect datasets, meta-train and meta-test one config (resumes an existing --out)");
  cmd->fallthrough();  // the global options may follow the subcommand
  cmd->footer("Global options (--set, --threads, --seed, --out, --kernels): see csro --help");
  auto file = std::make_shared<std::string>("configs/point_robot_quick.toml");
  cmd->add_option("config", *file, "config file (default: configs/point_robot_quick.toml)");
  out.push_back({cmd, [&globals, file]() -> int {
                   const config::Config cfg = resolve_and_check(globals, *file);
                   int rc = 2;
                   visit_env(cfg, *file, [&]<class E>(std::type_identity<E>) {
                     rc = run_pipeline<E>(cfg, *file, run_dir_of(globals, cfg, *file),
                                          globals.lock_wait(), dist::Reach::all_ranks);
                   });
                   return rc;
                 }});

  auto* col =
      root.add_subcommand("collect", "only collect the offline datasets of one config (resumable)");
  col->fallthrough();
  col->footer("Global options (--set, --threads, --seed, --out, --kernels): see csro --help");
  auto cfile = std::make_shared<std::string>();
  col->add_option("config", *cfile, "config file")->required();
  out.push_back(
      {col, [&globals, cfile]() -> int {
         config::Config cfg;
         dist::check_on_every_rank([&] {
           cfg = globals.resolve_config(*cfile);
           visit_env(cfg, *cfile,
                     [&]<class E>(std::type_identity<E>) { collect::check_config_for<E>(cfg); });
         });
         int rc = 2;
         visit_env(cfg, *cfile, [&]<class E>(std::type_identity<E>) {
           rc = collect_only<E>(cfg, *cfile, run_dir_of(globals, cfg, *cfile), globals.lock_wait());
         });
         return rc;
       }});

  struct SweepArgs {
    std::string file, seeds = "0-7", algos = "csro,focal,offpearl";
    int jobs = 1;
  };
  auto sw = root.add_subcommand(
      "sweep",
      "every (algo, seed) run of one config on one shared collection, resumable, in parallel");
  sw->fallthrough();
  sw->footer(
      "Runs go to <--out or util.out_dir>/<stem>-sweep/<stem>-<algo>-seed<S>; the datasets to "
      ".../collect.\n"
      "Global options (--set, --threads, --out, --kernels): see csro --help");
  auto args = std::make_shared<SweepArgs>();
  sw->add_option("config", args->file, "config file")->required();
  sw->add_option("--seeds", args->seeds, "seeds: A-B, a comma list, or one (default 0-7)");
  sw->add_option("--algos", args->algos,
                 "comma list of csro, focal, offpearl (default: all three)");
  sw->add_option("--jobs", args->jobs,
                 "runs at a time; --threads are split between them (default 1)")
      ->check(CLI::Range(1, 64));
  out.push_back(
      {sw, [&globals, args]() -> int {
         std::vector<std::int64_t> seeds;
         std::vector<std::string> algos;
         std::vector<config::Config> configs;
         dist::check_on_every_rank([&] {
           if (globals.seed_opt != nullptr && globals.seed_opt->count() > 0)
             throw Error({.key = "--seed", .expected = "--seeds with sweep", .found = "--seed"});
           seeds = parse_seeds(args->seeds);
           algos = parse_algos(args->algos);
           // each run's config exactly as `csro run --seed S --set algo.name=A` resolves it
           for (const std::string& algo : algos)
             for (std::int64_t seed : seeds) {
               Globals g = globals;
               g.sets.push_back("algo.name=" + algo);
               g.sets.push_back(fmt::format("util.seed={}", seed));
               configs.push_back(g.resolve_config(args->file));
               check_runnable(configs.back(), args->file);
             }
         });
         const config::Config& cfg = configs.front();
         const bool out_given = globals.out_opt != nullptr && globals.out_opt->count() > 0;
         const fs::path sweep_dir =
             out_given
                 ? fs::path(cfg.util.out_dir)
                 : fs::path(cfg.util.out_dir) / (fs::path(args->file).stem().string() + "-sweep");
         int rc = 2;
         visit_env(cfg, args->file, [&]<class E>(std::type_identity<E>) {
           rc = sweep<E>(configs, args->file, sweep_dir, algos, seeds, args->jobs,
                         globals.lock_wait());
         });
         return rc;
       }});
}

}  // namespace csro::app
