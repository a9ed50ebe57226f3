// `csro compare CONFIG --backends box2d,ode,mujoco`: one task family on several physics backends
// (engine/compare/compare.hpp says what is measured). Writes, in <--out or
// util.out_dir>/<stem>-compare: compare.json (every curve and figure), report.md with the tables,
// and the figures (.gp, .dat, .png; gnuplot). With --policy COLLECTION_DIR the returns include the
// collection's behaviour agents (their last checkpoint per test task, acting deterministically):
// trained on the config's own env.backend, run unchanged on every backend. With --meta-run RUN_DIR,
// a finished csro run is meta-tested on every backend too (the transfer gap;
// engine/app/meta_test.hpp).
#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include <fmt/format.h>

#include "engine/app/commands.hpp"
#include "engine/app/meta_test.hpp"
#include "engine/collect/collect.hpp"
#include "engine/compare/compare.hpp"
#include "engine/core/atomic_file.hpp"
#include "engine/core/error.hpp"
#include "engine/pipeline/meta_run.hpp"
#include "engine/report/report.hpp"
#include "envs/registry.hpp"

namespace csro::app {
namespace {

namespace fs = std::filesystem;

struct CompareArgs {
  std::string file, backends = "box2d,ode,mujoco", policy, meta_run;
  int sequences = 4, horizon = 0, episodes = 5;
};

std::vector<std::string> split_list(const std::string& s) {
  std::vector<std::string> out;
  std::size_t start = 0;
  while (start <= s.size()) {
    std::size_t end = s.find(',', start);
    if (end == std::string::npos) end = s.size();
    if (end > start) out.push_back(s.substr(start, end - start));
    start = end + 1;
  }
  return out;
}

template <envs::PhysicsEnv E, int H>
std::function<compare::Policy(int)> behaviour_policies_h(const config::Config& cfg,
                                                         const fs::path& dir) {
  using Agent = rl::SacAgent<E::kObsDim, E::kActDim, H>;
  const std::string hash = collect::dataset_hash(cfg);
  const std::int64_t label = collect::dataset_labels(cfg).back();
  return [cfg, dir, hash, label](int task) -> compare::Policy {
    const fs::path path = collect::checkpoint_path(dir, task, label);
    if (!fs::exists(path))
      throw Error({.file = path.string(),
                   .expected = "the behaviour checkpoint of the task's last dataset label",
                   .found = "no such file",
                   .message = "--policy names a collection directory of this config"});
    auto agent = std::make_shared<Agent>(cfg.collect, 0, static_cast<std::uint64_t>(task));
    agent->load(Checkpoint::read(path, hash));
    auto rng =
        std::make_shared<Rng>(0, "compare.policy", 0);  // unused: the policy acts deterministically
    return [agent, rng](std::span<const float> obs, std::span<float> action) {
      typename Agent::Obs o;
      for (int i = 0; i < E::kObsDim; ++i) o[i] = obs[static_cast<std::size_t>(i)];
      const typename Agent::Action a = agent->act(o, false, *rng);
      for (int i = 0; i < E::kActDim; ++i) action[static_cast<std::size_t>(i)] = a[i];
    };
  };
}

template <envs::PhysicsEnv E>
std::function<compare::Policy(int)> behaviour_policies(const config::Config& cfg,
                                                       const fs::path& dir) {
  std::function<compare::Policy(int)> out;
  [&]<std::size_t... I>(std::index_sequence<I...>) {
    ((cfg.collect.hidden_size == rl::kSacHiddenWidths[I]
          ? (out = behaviour_policies_h<E, rl::kSacHiddenWidths[I]>(cfg, dir), true)
          : false) ||
     ...);
  }
  (std::make_index_sequence<std::size(rl::kSacHiddenWidths)>{});
  if (!out)
    throw Error({.key = "collect.hidden_size",
                 .expected = "a compiled behaviour width (256 or 1024)",
                 .found = std::to_string(cfg.collect.hidden_size)});
  return out;
}

int run_compare(const Globals& globals, const CompareArgs& args) {
  const config::Config cfg = globals.resolve_config(args.file);
  const std::vector<std::string> backends = split_list(args.backends);
  if (backends.size() < 2)
    throw Error({.key = "--backends",
                 .expected = "at least two comma-separated backends, e.g. box2d,ode",
                 .found = args.backends});
  // a backend against itself reports zero divergence, which reads as agreement
  for (std::size_t i = 0; i < backends.size(); ++i)
    if (std::find(backends.begin() + static_cast<std::ptrdiff_t>(i) + 1, backends.end(),
                  backends[i]) != backends.end())
      throw Error({.key = "--backends", .expected = "each backend once", .found = args.backends});
  if (envs::find_env(cfg.env.name) == nullptr)
    throw Error({.file = args.file,
                 .key = "env.name",
                 .expected = envs::known_env_names(),
                 .found = cfg.env.name});
  if (cfg.env.backend == "none")
    throw Error({.file = args.file,
                 .key = "env.name",
                 .expected = "a simulated robot (the point robot has no physics to compare)",
                 .found = cfg.env.name});

  const envs::TaskFamily family = collect::task_family(cfg.env);
  std::vector<std::unique_ptr<compare::Sim>> sims;
  std::function<compare::Policy(int)> trained;
  for (const std::string& backend : backends) {
    bool physics = false;
    const bool found = envs::visit(cfg.env.name, backend, [&]<class E>(std::type_identity<E>) {
      if constexpr (envs::PhysicsEnv<E>) {
        physics = true;
        sims.push_back(std::make_unique<compare::SimOf<E>>(family));
        if (!args.policy.empty() && !trained && backend == cfg.env.backend)
          trained = behaviour_policies<E>(cfg, args.policy);
      }
    });
    if (!found)
      throw Error({.key = "--backends",
                   .expected = "backends " + envs::known_backends(cfg.env.name) + " of " +
                               cfg.env.name +
                               (CSRO_HAVE_MUJOCO ? "" : " (this build has no MuJoCo)"),
                   .found = backend});
    if (!physics)
      throw Error({.key = "env.name",
                   .expected = "a simulated robot (the point robot has no physics to compare)",
                   .found = cfg.env.name});
  }
  if (!args.policy.empty() && !trained)
    throw Error({.key = "--policy",
                 .expected = "the config's env.backend (\"" + cfg.env.backend +
                             "\") among --backends: the behaviour agents were trained there",
                 .found = args.backends});

  compare::Options opt;
  opt.sequences = args.sequences;
  opt.horizon = args.horizon;
  opt.episodes = args.episodes;
  opt.seed = static_cast<std::uint64_t>(cfg.util.seed);
  opt.tasks = pipeline::split_tasks(cfg, args.file).eval;

  const bool out_given = globals.out_opt != nullptr && globals.out_opt->count() > 0;
  const fs::path dir =
      out_given ? fs::path(cfg.util.out_dir)
                : fs::path(cfg.util.out_dir) / (fs::path(args.file).stem().string() + "-compare");
  const std::string gnuplot =
      report::find_gnuplot();  // before the work: a missing gnuplot fails fast

  std::fprintf(stderr,
               "csro: compare %s on %s: %d random sequences, %zu test tasks x %d episodes%s\n",
               cfg.env.name.c_str(), args.backends.c_str(), opt.sequences, opt.tasks.size(),
               opt.episodes, trained ? ", with the behaviour policies" : "");
  std::optional<compare::Transfer> transfer;  // first: a bad run directory fails before the rest
  if (!args.meta_run.empty()) {
    std::fprintf(stderr, "csro: meta-testing %s on %s\n", args.meta_run.c_str(),
                 args.backends.c_str());
    transfer = meta_test_on_backends(args.meta_run, cfg.env.name, backends, cfg.util.threads);
  }
  compare::Result result = compare::run(cfg.env.name, sims, opt, trained ? &trained : nullptr);
  result.transfer = std::move(transfer);

  report::render_report(compare::to_report(result), dir, gnuplot);
  write_file_atomic(dir / "compare.json", compare::to_json(result).dump(1) + "\n");
  if (!result.returns.empty())
    std::printf("%-8s %-8s %12s %12s\n", "backend", "policy", "mean", "std");
  for (const compare::ReturnStats& s : result.returns)
    std::printf("%-8s %-8s %12.2f %12.2f\n", s.backend.c_str(), s.policy.c_str(), s.mean, s.std);
  if (result.transfer) {
    std::printf("%-8s %12s %12s %12s  (%s, meta-trained on %s)\n", "backend", "np_online",
                "offline", "prior", result.transfer->algo.c_str(),
                result.transfer->trained_on.c_str());
    for (const compare::TransferStats& s : result.transfer->per_backend)
      std::printf("%-8s %12.2f %12.2f %12.2f\n", s.backend.c_str(), s.np_online, s.offline,
                  s.prior);
  }
  for (const compare::Divergence& d : result.random)
    std::printf("%s vs %s after %d random-action steps: joints %.4g rad RMS, root %.4g m\n",
                d.a.c_str(), d.b.c_str(), result.horizon, d.joint_rms.back(), d.root_pos.back());
  std::printf("report: %s\n", (dir / "report.md").string().c_str());
  return 0;
}

}  // namespace

void add_compare_command(CLI::App& root, Globals& globals, std::vector<Command>& out) {
  auto* cmd = root.add_subcommand(
      "compare", "one task on several physics backends: trajectory divergence and returns");
  cmd->fallthrough();
  cmd->footer(
      "Writes report.md, compare.json and figures to <--out or util.out_dir>/<stem>-compare.\n"
      "Global options (--set, --seed, --out): see csro --help");
  auto args = std::make_shared<CompareArgs>();
  cmd->add_option("config", args->file, "config file")->required();
  cmd->add_option("--backends", args->backends,
                  "comma list of at least two of box2d, ode, mujoco (default: all three)");
  cmd->add_option("--sequences", args->sequences, "random open-loop sequences (default 4)")
      ->check(CLI::Range(0, 1000));
  cmd->add_option("--horizon", args->horizon,
                  "env steps per sequence (default: the env's episode length)")
      ->check(CLI::Range(1, 100000));
  cmd->add_option("--episodes", args->episodes,
                  "episodes per test task for the returns (default 5)")
      ->check(CLI::Range(0, 10000));
  cmd->add_option("--policy", args->policy,
                  "a collection directory of this config: adds its behaviour agents' returns");
  cmd->add_option("--meta-run", args->meta_run,
                  "a finished csro run of this robot (its directory): meta-tests it on every "
                  "backend (the transfer gap)");
  out.push_back({cmd, [&globals, args]() -> int { return run_compare(globals, *args); }});
}

}  // namespace csro::app
