// `csro run`, `csro collect` and `csro sweep`: parse the command line, resolve and check the
// config on every rank, and call the pipeline (engine/pipeline/commands.hpp), which does the rest.
#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <map>
#include <memory>
#include <set>
#include <sstream>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include <fmt/format.h>

#include "engine/app/commands.hpp"
#include "engine/collect/plan.hpp"
#include "engine/config/value_text.hpp"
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

// One --grid KEY=V1,V2,...: the key, its values as given, and the whole argument for messages.
struct GridAxis {
  std::string key;
  std::vector<std::string> values;
  std::string text;
};

std::string trimmed(std::string_view s) {
  while (!s.empty() && (s.front() == ' ' || s.front() == '\t')) s.remove_prefix(1);
  while (!s.empty() && (s.back() == ' ' || s.back() == '\t')) s.remove_suffix(1);
  return std::string(s);
}

// "V1,V2,..." split at the commas outside brackets and quotes, so a list value keeps its own
// ("data.train_epoch=[100, 300, 100],[200, 300, 100]")
std::vector<std::string> split_values(std::string_view text) {
  std::vector<std::string> out;
  std::string cur;
  int depth = 0;
  char quote = 0;
  for (const char c : text) {
    if (quote != 0) {
      if (c == quote) quote = 0;
    } else if (c == '"' || c == '\'') {
      quote = c;
    } else if (c == '[') {
      ++depth;
    } else if (c == ']') {
      --depth;
    } else if (c == ',' && depth == 0) {
      out.push_back(trimmed(cur));
      cur.clear();
      continue;
    }
    cur += c;
  }
  out.push_back(trimmed(cur));
  return out;
}

// The --grid options, each checked on its own and against --set; the values' types are checked
// when each run's config is resolved (the loader's errors, "from --grid KEY=V").
std::vector<GridAxis> parse_grid(const std::vector<std::string>& texts,
                                 const std::vector<std::string>& sets) {
  config::Config probe;
  const std::vector<config::Field> fields = config::fields_of(probe);
  std::vector<GridAxis> out;
  for (const std::string& text : texts) {
    const std::size_t eq = text.find('=');
    const std::string key = trimmed(std::string_view(text).substr(0, eq));
    if (eq == std::string::npos || key.empty())
      throw Error({.key = "--grid",
                   .expected = "KEY=V1,V2,... (e.g. --grid algo.club_loss_weight=5,25,100)",
                   .found = config::quote(text)});
    auto bad = [&](std::string message, std::string expected, std::string found = "") {
      return Error({.key = key,
                    .expected = std::move(expected),
                    .found = std::move(found),
                    .message = fmt::format("--grid {}: {}", text, message)});
    };
    const auto field = std::find_if(fields.begin(), fields.end(),
                                    [&](const config::Field& f) { return f.key == key; });
    if (field == fields.end()) {
      const std::string best = config::closest_key(key);
      throw bad(best.empty() ? "unknown key" : fmt::format("unknown key, did you mean '{}'?", best),
                "a key of the schema (all are listed in configs/defaults.toml)");
    }
    if (key == "algo.name") throw bad("the sweep's --algos sets it", "--algos A,B");
    if (key == "util.seed") throw bad("the sweep's --seeds sets it", "--seeds A-B");
    if (!field->hashed)
      throw bad("it does not change what a run computes (it is outside the config hash)",
                "a key that changes results");
    for (const GridAxis& a : out)
      if (a.key == key)
        throw bad("the key is in two --grid options",
                  "each key in one --grid (several keys make their cartesian product)",
                  "--grid " + a.text);
    for (const std::string& set : sets)
      if (const config::Override o = config::parse_override(set); o.key == key)
        throw bad("the key is given both in --set and --grid", "each key in one of them",
                  "--set " + set);
    GridAxis axis{key, split_values(std::string_view(text).substr(eq + 1)), text};
    if (axis.values.size() == 1 && axis.values.front().empty())
      throw bad("no values", "KEY=V1,V2,... with at least one value");
    if (std::find(axis.values.begin(), axis.values.end(), "") != axis.values.end())
      throw bad("an empty value in the list", "KEY=V1,V2,... with no empty value");
    out.push_back(std::move(axis));
  }
  return out;
}

// The value of `key` in `cfg` as config.toml writes it.
std::string value_in(const config::Config& cfg, const std::string& key) {
  config::Config copy = cfg;  // fields_of points into a mutable config; this one is only read
  for (const config::Field& f : config::fields_of(copy))
    if (f.key == key) return config::value_text(f);
  return "";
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

struct SweepArgs {
  std::string file, seeds = "0-7", algos = default_algos();
  std::vector<std::string> grid;
  int jobs = 1;
};

// What a sweep runs: its runs in pipeline::sweep's order, and the lists they come from.
struct SweepPlan {
  std::vector<std::int64_t> seeds;
  std::vector<std::string> algos, grid_keys;
  std::vector<pipeline::SweepRun> runs;
};

// The grid points as value indices, the first --grid slowest (one empty point without --grid).
std::vector<std::vector<std::size_t>> grid_points(const std::vector<GridAxis>& grid) {
  std::vector<std::vector<std::size_t>> points{{}};
  for (const GridAxis& a : grid) {
    std::vector<std::vector<std::size_t>> next;
    for (const auto& p : points)
      for (std::size_t v = 0; v < a.values.size(); ++v) {
        next.push_back(p);
        next.back().push_back(v);
      }
    points = std::move(next);
  }
  return points;
}

// The checks that need the resolved runs: two values of one key that are one value ("5" and
// "5.0"), a key that changes the shared datasets, two runs in one directory.
void check_sweep_runs(const std::vector<GridAxis>& grid,
                      const std::vector<std::vector<std::size_t>>& points, std::size_t n_seeds,
                      const std::vector<pipeline::SweepRun>& runs, const std::string& stem) {
  // the runs of the first algo and seed, one per grid point, are runs[p * n_seeds]
  for (std::size_t k = 0; k < grid.size(); ++k) {
    std::map<std::string, std::size_t> given;  // config.toml's text -> value index
    for (std::size_t p = 0; p < points.size(); ++p) {
      const std::string& text = runs[p * n_seeds].point[k].second;
      const std::size_t v = points[p][k];
      if (const auto [it, fresh] = given.emplace(text, v); !fresh && it->second != v)
        throw Error({.key = grid[k].key,
                     .expected = "distinct values",
                     .found = fmt::format("{} and {}, both {}", grid[k].values[it->second],
                                          grid[k].values[v], text),
                     .message = "--grid " + grid[k].text + ": a value given twice"});
    }
  }
  // every run reads the one collection
  const std::string data_hash = collect::dataset_hash(runs.front().cfg);
  for (const pipeline::SweepRun& r : runs)
    if (collect::dataset_hash(r.cfg) != data_hash)
      for (std::size_t k = 0; k < grid.size(); ++k)
        if (r.point[k] != runs.front().point[k])
          throw Error({.key = grid[k].key,
                       .expected = "a key the datasets do not depend on (not in [env], [data] or "
                                   "[collect], but data.n_trj and data.replay_buffer_size)",
                       .message = "--grid " + grid[k].text +
                                  ": the runs of a sweep share one collection, and this key "
                                  "changes its datasets"});
  std::set<std::string> names;
  for (const pipeline::SweepRun& r : runs)
    if (const std::string name = pipeline::sweep_run_name(stem, r); !names.insert(name).second)
      throw Error({.expected = "distinct seeds, algos and grid values",
                   .found = name,
                   .message = "two runs of the sweep would share one run directory"});
}

// Every run of the sweep, algo-major, then the grid points, then seed-minor, each config exactly
// as `csro run --seed S --set algo.name=A --set KEY=V...` resolves it (the grid keys are none of
// --set's, so the order of the overrides does not matter); every check before anything is made.
SweepPlan plan_sweep(const Globals& globals, const SweepArgs& args) {
  if (globals.seed_opt != nullptr && globals.seed_opt->count() > 0)
    throw Error({.key = "--seed", .expected = "--seeds with sweep", .found = "--seed"});
  SweepPlan plan;
  plan.seeds = parse_seeds(args.seeds);
  plan.algos = parse_algos(args.algos);
  const std::vector<GridAxis> grid = parse_grid(args.grid, globals.sets);
  for (const GridAxis& a : grid) plan.grid_keys.push_back(a.key);
  const std::vector<std::vector<std::size_t>> points = grid_points(grid);
  for (const std::string& algo : plan.algos)
    for (const auto& p : points)
      for (std::int64_t seed : plan.seeds) {
        Globals g = globals;
        g.sets.push_back("algo.name=" + algo);
        g.sets.push_back(fmt::format("util.seed={}", seed));
        for (std::size_t k = 0; k < grid.size(); ++k) {
          const std::string& v = grid[k].values[p[k]];
          g.grid_point.push_back({grid[k].key, v, fmt::format("{}={}", grid[k].key, v), "--grid"});
        }
        pipeline::SweepRun run{g.resolve_config(args.file), {}};
        pipeline::check_runnable(run.cfg, args.file);
        for (const GridAxis& a : grid) run.point.emplace_back(a.key, value_in(run.cfg, a.key));
        plan.runs.push_back(std::move(run));
      }
  check_sweep_runs(grid, points, plan.seeds.size(), plan.runs, fs::path(args.file).stem().string());
  return plan;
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

  auto sw = root.add_subcommand(
      "sweep",
      "every (algo, seed) run of one config, or of a grid of values, on one shared collection, "
      "resumable, in parallel");
  sw->fallthrough();
  sw->footer(
      "Runs go to <--out or util.out_dir>/<stem>-sweep/<stem>-<algo>-seed<S>; the datasets to "
      ".../collect.\n"
      "--grid KEY=V1,V2,... runs each value as `csro run --set KEY=V` would; several --grid make "
      "their cartesian product, each point run for every algo and seed, into "
      "<stem>-<algo>-<name>=<value>[-<name>=<value>...]-seed<S>, e.g. "
      "point_robot-csro-club_loss_weight=5.0-seed0 (<name>: the key without its table unless "
      "another table has that name; <value>: as config.toml writes it, quotes, brackets and "
      "spaces dropped, commas as '_'). A grid key may not also be in --set, be algo.name or "
      "util.seed, or change the shared datasets. sweep.csv and the table gain a column per grid "
      "key.\n"
      "Global options (--set, --threads, --out, --kernels): see csro --help");
  auto args = std::make_shared<SweepArgs>();
  sw->add_option("config", args->file, "config file")->required();
  sw->add_option("--seeds", args->seeds, "seeds: A-B, a comma list, or one (default 0-7)");
  sw->add_option("--algos", args->algos,
                 "comma list of " + learners::known_names() + " (default: all of them)");
  sw->add_option("--grid", args->grid,
                 "KEY=V1,V2,...: a run per value (repeatable: the cartesian product), e.g. "
                 "--grid algo.club_loss_weight=5,25,100")
      ->expected(1)
      ->take_all();
  sw->add_option("--jobs", args->jobs,
                 "runs at a time; --threads are split between them (default 1)")
      ->check(CLI::Range(1, 64));
  out.push_back(
      {sw, [&globals, args]() -> int {
         SweepPlan plan;
         dist::check_on_every_rank([&] { plan = plan_sweep(globals, *args); });
         const config::Config& cfg = plan.runs.front().cfg;
         const bool out_given = globals.out_opt != nullptr && globals.out_opt->count() > 0;
         const fs::path sweep_dir =
             out_given
                 ? fs::path(cfg.util.out_dir)
                 : fs::path(cfg.util.out_dir) / (fs::path(args->file).stem().string() + "-sweep");
         return pipeline::sweep(std::move(plan.runs), args->file, sweep_dir, plan.algos, plan.seeds,
                                plan.grid_keys, args->jobs, globals.lock_wait());
       }});
}

}  // namespace csro::app
