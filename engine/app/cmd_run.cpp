// `csro run CONFIG`: collect the offline datasets, meta-train, meta-test, and write the results.
// Every stage resumes: finished collection tasks are skipped (their datasets carry the config's
// hash) and training continues from checkpoints/latest.ckpt.
#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include <chrono>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <span>
#include <string>
#include <vector>

#include "engine/app/commands.hpp"
#include "engine/collect/collect.hpp"
#include "engine/core/atomic_file.hpp"
#include "engine/core/error.hpp"
#include "engine/pipeline/meta_run.hpp"
#include "envs/registry.hpp"

namespace csro::app {
namespace {

namespace fs = std::filesystem;

// The learner sizes compiled for each environment (spec 6.1): latent, context layout and the
// largest meta-batch T, context N and RL batch B a config may ask for.
template <class E>
struct LearnerDims;
template <>
struct LearnerDims<envs::PointRobot> {
  using type = meta::Dims<2, 2, 20, false, 16, 1024, 256>;
};

// A run directory belongs to one config: refuse to mix outputs of two.
void claim_run_dir(const config::Config& cfg, const fs::path& dir) {
  const fs::path existing = dir / "config.toml";
  if (fs::exists(existing)) {
    std::ifstream in(existing);
    std::string first;
    std::getline(in, first);
    const std::string hash = config::hash_hex(cfg);
    if (first.find(hash) == std::string::npos)
      throw Error({.file = existing.string(), .expected = "config hash " + hash,
                   .found = first + " (use another --out)",
                   .message = "this run directory holds a run of another config"});
  }
  std::error_code ec;
  fs::create_directories(dir, ec);
  if (ec)
    throw Error({.file = dir.string(), .message = "cannot create the run directory: " + ec.message(),
                 .exit_code = 1});
  config::write_resolved(cfg, dir);
  // a killed run may have left half-written temporaries; their complete versions get rewritten
  for (const char* sub : {"", "checkpoints", "behavior"}) remove_stale_temporaries(dir / sub);
  remove_stale_temporaries(collect::dataset_dir(cfg, dir));
}

template <class E>
int run_pipeline(const config::Config& cfg, const std::string& file, const fs::path& dir) {
  using D = typename LearnerDims<E>::type;
  ThreadPool pool(cfg.util.threads);
  meta::Trainer<D>::check_config(cfg, file);  // before any long work
  claim_run_dir(cfg, dir);

  std::fprintf(stderr, "csro: run %s (%s, %s, seed %lld) in %s\n", file.c_str(), std::string(E::kName).c_str(),
               cfg.algo.name.c_str(), static_cast<long long>(cfg.util.seed), dir.string().c_str());
  const auto t0 = std::chrono::steady_clock::now();
  collect::Options copt;
  copt.progress = true;
  const collect::Result collected = collect::collect<E>(cfg, pool, dir, copt);
  const auto t1 = std::chrono::steady_clock::now();
  std::fprintf(stderr, "csro: collect done: %zu tasks collected, %zu found complete, %.1f s, %.1f GFLOP/s per core in updates\n",
               collected.timing.size(), collected.skipped.size(),
               std::chrono::duration<double>(t1 - t0).count(), collected.update_gflops());

  pipeline::MetaRun<E, D> run(cfg, file, dir, pool);
  run.load_datasets();
  const pipeline::EvalSummary last = run.train_and_evaluate(true);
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
  nlohmann::json results = {
      {"env", std::string(E::kName)},
      {"algo", cfg.algo.name},
      {"seed", cfg.util.seed},
      {"config_hash", run.config_hash()},
      {"iteration", cfg.algo.num_iterations - 1},
      {"test_return",
       {{"np_online", last.mean[static_cast<int>(eval::Protocol::np_online)]},
        {"offline", last.mean[static_cast<int>(eval::Protocol::offline)]},
        {"prior", last.mean[static_cast<int>(eval::Protocol::prior)]}}},
      {"per_task", per_task},
      {"wall_seconds", wall},
      {"stage_seconds",
       {{"collect", std::chrono::duration<double>(t1 - t0).count()},
        {"train_eval", std::chrono::duration<double>(t2 - t1).count()}}}};
  write_file_atomic(dir / "results.json", results.dump(2) + "\n");

  std::printf("\n%s / %s / seed %lld  (test tasks, last iteration, mean of %d runs each)\n",
              std::string(E::kName).c_str(), cfg.algo.name.c_str(), static_cast<long long>(cfg.util.seed),
              cfg.algo.num_evals);
  std::printf("%6s %12s %12s %12s\n", "task", "np_online", "offline", "prior");
  for (const auto& ts : last.per_task)
    std::printf("%6d %12.3f %12.3f %12.3f\n", ts.task, ts.by_protocol[2], ts.by_protocol[1], ts.by_protocol[0]);
  std::printf("%6s %12.3f %12.3f %12.3f\n", "mean", last.mean[2], last.mean[1], last.mean[0]);
  std::printf("wall %.1f s (collect %.1f s, train+eval %.1f s); results in %s\n", wall,
              std::chrono::duration<double>(t1 - t0).count(), std::chrono::duration<double>(t2 - t1).count(),
              (dir / "results.json").string().c_str());
  return 0;
}

}  // namespace

void add_run_command(CLI::App& root, Globals& globals, std::vector<Command>& out) {
  auto* cmd = root.add_subcommand(
      "run", "collect datasets, meta-train and meta-test one config (resumes an existing --out)");
  cmd->fallthrough();  // the global options may follow the subcommand
  cmd->footer("Global options (--set, --threads, --seed, --out, --kernels): see csro --help");
  auto file = std::make_shared<std::string>("configs/point_robot_quick.toml");
  cmd->add_option("config", *file, "config file (default: configs/point_robot_quick.toml)");
  out.push_back({cmd, [&globals, file]() -> int {
                   const config::Config cfg = globals.resolve_config(*file);
                   // --out names the run directory itself; otherwise each (config, algo, seed)
                   // gets its own folder under util.out_dir
                   const bool out_given = globals.out_opt != nullptr && globals.out_opt->count() > 0;
                   const fs::path dir =
                       out_given ? fs::path(cfg.util.out_dir)
                                 : fs::path(cfg.util.out_dir) /
                                       fmt::format("{}-{}-seed{}", fs::path(*file).stem().string(),
                                                   cfg.algo.name, cfg.util.seed);
                   int rc = 2;
                   if (!envs::visit(cfg.env.name, [&]<class E>(std::type_identity<E>) {
                         rc = run_pipeline<E>(cfg, *file, dir);
                       }))
                     throw Error({.file = *file, .key = "env.name", .expected = envs::known_env_names(),
                                  .found = cfg.env.name});
                   return rc;
                 }});
}

}  // namespace csro::app
