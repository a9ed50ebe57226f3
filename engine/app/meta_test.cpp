#include "engine/app/meta_test.hpp"

#include <algorithm>
#include <type_traits>

#include "engine/config/config.hpp"
#include "engine/core/error.hpp"
#include "engine/core/thread_pool.hpp"
#include "engine/pipeline/dispatch.hpp"
#include "engine/pipeline/meta_run.hpp"
#include "envs/registry.hpp"

namespace csro::app {

namespace fs = std::filesystem;

compare::Transfer meta_test_on_backends(const fs::path& run_dir, const std::string& env,
                                        const std::vector<std::string>& backends, int threads) {
  const fs::path file = run_dir / "config.toml";
  if (!fs::exists(file))
    throw Error(
        {.file = file.string(),
         .key = "--meta-run",
         .expected = "the directory of a finished csro run (config.toml, checkpoints/latest.ckpt)",
         .found = "no such file"});
  config::Config cfg = config::load_file(file);
  if (cfg.env.name != env)
    throw Error({.file = file.string(),
                 .key = "env.name",
                 .expected = env + " (the robot being compared)",
                 .found = cfg.env.name});
  if (std::find(backends.begin(), backends.end(), cfg.env.backend) == backends.end())
    throw Error(
        {.file = file.string(),
         .key = "env.backend",
         .expected =
             "one of --backends: the run is meta-tested on its own backend too, as the baseline",
         .found = cfg.env.backend});
  cfg.util.threads = threads;

  compare::Transfer t;
  t.run_dir = run_dir.string();
  t.algo = cfg.algo.name;
  t.seed = cfg.util.seed;
  t.trained_on = cfg.env.backend;
  ThreadPool pool(threads);
  pipeline::visit_run(cfg, file.string(), [&]<class E, class R>() {
    if constexpr (envs::PhysicsEnv<E>) {
      pipeline::MetaRun<E, R> run(cfg, file.string(), run_dir, pool);
      run.load_datasets();
      run.load_trained();
      t.tasks = run.split().eval;
      for (const std::string& backend : backends)
        envs::visit(cfg.env.name, backend, [&]<class Eb>(std::type_identity<Eb>) {
          if constexpr (Eb::kName == E::kName) {
            const pipeline::EvalSummary s = run.template evaluate<Eb>(cfg.algo.num_iterations - 1);
            compare::TransferStats row;
            row.backend = backend;
            row.np_online = s.mean_of(eval::Protocol::np_online);
            row.offline = s.mean_of(eval::Protocol::offline);
            row.prior = s.mean_of(eval::Protocol::prior);
            for (const auto& ts : s.per_task)
              row.np_online_per_task.push_back(
                  ts.by_protocol[static_cast<int>(eval::Protocol::np_online)]);
            t.per_backend.push_back(std::move(row));
          }
        });
    }
  });
  return t;
}

}  // namespace csro::app
