// `csro run`, `csro collect` and `csro sweep`: parse the command line, resolve and check the
// config on every rank, and call the pipeline (engine/pipeline/commands.hpp), which does the rest.
#include <cstdio>
#include <filesystem>
#include <memory>
#include <sstream>
#include <string>
#include <vector>

#include <fmt/format.h>

#include "engine/app/commands.hpp"
#include "engine/core/error.hpp"
#include "engine/dist/world.hpp"
#include "engine/learners/registry.hpp"
#include "engine/pipeline/commands.hpp"

namespace csro::app {
namespace {

namespace fs = std::filesystem;

// --out names the run directory itself; otherwise each (config, algo, seed) gets its own folder
// under util.out_dir.
fs::path run_dir_of(const Globals& globals, const config::Config& cfg, const std::string& file) {
  const bool out_given = globals.out_opt != nullptr && globals.out_opt->count() > 0;
  return out_given ? fs::path(cfg.util.out_dir)
                   : fs::path(cfg.util.out_dir) / fmt::format("{}-{}-seed{}",
                                                              fs::path(file).stem().string(),
                                                              cfg.algo.name, cfg.util.seed);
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
    throw Error({.key = "--algos",
                 .expected = "a comma list of " + learners::known_names(),
                 .found = text});
  return out;
}

// every registered learner, for sweep's default --algos
std::string default_algos() {
  std::string out = learners::known_names();
  std::erase(out, ' ');
  return out;
}

// The config of a pipeline command, every check made on every rank before anything is written
// (in an MPI job one error is printed, by the lowest rank that has it).
config::Config resolve_and_check(const Globals& globals, const std::string& file) {
  config::Config cfg;
  dist::check_on_every_rank([&] {
    cfg = globals.resolve_config(file);
    pipeline::check_runnable(cfg, file);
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
                   return pipeline::run(cfg, *file, run_dir_of(globals, cfg, *file),
                                        globals.lock_wait(), dist::Reach::all_ranks);
                 }});

  auto* col =
      root.add_subcommand("collect", "only collect the offline datasets of one config (resumable)");
  col->fallthrough();
  col->footer("Global options (--set, --threads, --seed, --out, --kernels): see csro --help");
  auto cfile = std::make_shared<std::string>();
  col->add_option("config", *cfile, "config file")->required();
  out.push_back({col, [&globals, cfile]() -> int {
                   config::Config cfg;
                   dist::check_on_every_rank([&] {
                     cfg = globals.resolve_config(*cfile);
                     pipeline::check_collectable(cfg, *cfile);
                   });
                   return pipeline::collect(cfg, *cfile, run_dir_of(globals, cfg, *cfile),
                                            globals.lock_wait());
                 }});

  struct SweepArgs {
    std::string file, seeds = "0-7", algos = default_algos();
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
                 "comma list of " + learners::known_names() + " (default: all of them)");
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
               pipeline::check_runnable(configs.back(), args->file);
             }
         });
         const config::Config& cfg = configs.front();
         const bool out_given = globals.out_opt != nullptr && globals.out_opt->count() > 0;
         const fs::path sweep_dir =
             out_given
                 ? fs::path(cfg.util.out_dir)
                 : fs::path(cfg.util.out_dir) / (fs::path(args->file).stem().string() + "-sweep");
         return pipeline::sweep(configs, args->file, sweep_dir, algos, seeds, args->jobs,
                                globals.lock_wait());
       }});
}

}  // namespace csro::app
