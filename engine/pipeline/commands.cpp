#include "engine/pipeline/commands.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <optional>
#include <string_view>
#include <type_traits>

#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include "engine/collect/collect.hpp"
#include "engine/core/atomic_file.hpp"
#include "engine/core/thread_pool.hpp"
#include "engine/dist/world.hpp"
#include "engine/pipeline/dispatch.hpp"
#include "engine/pipeline/run_dir.hpp"
#include "engine/pipeline/stages.hpp"

namespace csro::pipeline {

namespace fs = std::filesystem;

void check_runnable(const config::Config& cfg, const std::string& file) {
  visit_run(cfg, file, [&]<class E, class R>() {
    collect::check_config_for<E>(cfg);
    MetaRun<E, R>::Learner::check_config(cfg, file);
  });
}

void check_collectable(const config::Config& cfg, const std::string& file) {
  visit_env(cfg, file, [&]<class E>(std::type_identity<E>) { collect::check_config_for<E>(cfg); });
}

int run(const config::Config& cfg, const std::string& file, const fs::path& dir, DirLock::Wait wait,
        dist::Reach reach, bool interactive) {
  int rc = 2;
  visit_run(cfg, file, [&]<class E, class R>() {
    rc = run_stages<E, R>(cfg, file, dir, wait, reach, interactive);
  });
  return rc;
}

int collect(const config::Config& cfg, const std::string& file, const fs::path& dir,
            DirLock::Wait wait) {
  int rc = 2;
  visit_env(cfg, file,
            [&]<class E>(std::type_identity<E>) { rc = collect_stage<E>(cfg, file, dir, wait); });
  return rc;
}

namespace {
struct SweepPair {
  config::Config cfg;
  std::vector<std::pair<std::string, std::string>> point;
  fs::path dir;
};

// A grid key's name in run directories and the table: without its table when that name is the
// schema's only one (club_loss_weight), else the whole key (algo.batch_size, collect.batch_size).
std::string grid_name(const std::string& key) {
  const auto leaf = [](std::string_view k) { return k.substr(k.find('.') + 1); };
  int same = 0;
  for (const std::string& k : config::all_keys()) same += leaf(k) == leaf(key) ? 1 : 0;
  return same == 1 ? std::string(leaf(key)) : key;
}

// config.toml's text of a value, made a safe piece of a file name (sweep_run_name)
std::string grid_value(const std::string& text) {
  std::string out;
  for (const char c : text) {
    if (c == '"' || c == '[' || c == ']' || c == ' ') continue;
    const bool safe = (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') ||
                      c == '.' || c == '_' || c == '+' || c == '-';
    out += safe ? c : '_';
  }
  return out;
}

// a grid value in sweep.csv: a string without its TOML quotes; RFC 4180 quoting when needed
std::string csv_cell(std::string text) {
  if (text.size() >= 2 && text.front() == '"' && text.back() == '"' &&
      text.find('\\') == std::string::npos)
    text = text.substr(1, text.size() - 2);
  if (text.find_first_of(",\"\n\r") == std::string::npos) return text;
  std::string out = "\"";
  for (const char c : text) out += c == '"' ? std::string("\"\"") : std::string(1, c);
  return out + "\"";
}

std::string mean_std_cell(const std::vector<double>& v) {
  double mean = 0, var = 0;
  for (double x : v) mean += x;
  mean /= static_cast<double>(v.size());
  for (double x : v) var += (x - mean) * (x - mean);
  const double sd = v.size() > 1 ? std::sqrt(var / static_cast<double>(v.size() - 1)) : 0.0;
  return fmt::format("{:.2f} +- {:.2f}", mean, sd);
}

}  // namespace

std::string grid_label(const std::vector<std::pair<std::string, std::string>>& point) {
  std::string out;
  for (const auto& [key, value] : point)
    out += fmt::format("{}{}={}", out.empty() ? "" : " ", grid_name(key), grid_value(value));
  return out;
}

std::string sweep_run_name(const std::string& stem, const SweepRun& run) {
  std::string grid;
  for (const auto& [key, value] : run.point)
    grid += fmt::format("{}={}-", grid_name(key), grid_value(value));
  return fmt::format("{}-{}-{}seed{}", stem, run.cfg.algo.name, grid, run.cfg.util.seed);
}

// `csro sweep`: one collection in <root>/collect shared by every run in <root>/<sweep_run_name>.
// A run's bytes do not depend on its thread count or its data.dir (neither is in the config
// hash), so each equals `csro run CONFIG --seed S --set algo.name=A [--set KEY=V...]` alone.
int sweep(std::vector<SweepRun> runs, const std::string& file, const fs::path& root,
          const std::vector<std::string>& algos, const std::vector<std::int64_t>& seeds,
          const std::vector<std::string>& grid_keys, int jobs, DirLock::Wait wait) {
  const std::string stem = fs::path(file).stem().string();
  const fs::path cdir = root / "collect";
  const int threads = runs.front().cfg.util.threads;
  const int per_job = std::max(1, threads / jobs);
  std::vector<SweepPair> pairs;
  for (SweepRun& r : runs) {
    check_runnable(r.cfg, file);  // every check before anything is written
    const fs::path dir = root / sweep_run_name(stem, r);
    r.cfg.util.threads = per_job;
    r.cfg.data.dir = cdir.string();
    pairs.push_back({std::move(r.cfg), std::move(r.point), dir});
  }
  const std::size_t points = pairs.size() / (algos.size() * seeds.size());
  // "csro seed 0", or "csro club_loss_weight=5.0 seed 0" in a grid
  auto run_name = [&](const SweepPair& p) {
    const std::string label = grid_label(p.point);
    return fmt::format("{}{}{} seed {}", p.cfg.algo.name, label.empty() ? "" : " ", label,
                       p.cfg.util.seed);
  };

  const bool spread = dist::distributed();
  if (dist::is_root())
    std::fprintf(stderr,
                 "csro: sweep %s: %zu runs (%zu algos x %s%zu seeds), %d at a time with %d threads "
                 "each%s, in %s\n",
                 file.c_str(), pairs.size(), algos.size(),
                 grid_keys.empty() ? "" : fmt::format("{} grid points x ", points).c_str(),
                 seeds.size(), jobs, per_job,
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
    collect::Result c;
    visit_env(pairs.front().cfg, file, [&]<class E>(std::type_identity<E>) {
      c = collect::collect<E>(pairs.front().cfg, pool, root, copt);
    });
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
            run(pairs[i].cfg, file, pairs[i].dir, wait, dist::Reach::this_process,
                jobs == 1 && !spread);
            return std::string();
          },
      .name = [&](std::size_t i) { return run_name(pairs[i]); },
      .on_done =
          [&](const dist::UnitRecord& r, std::size_t done) {
            const double spent =
                std::chrono::duration<double>(std::chrono::steady_clock::now() - t1).count();
            std::fprintf(
                stderr, "csro: sweep %zu/%zu runs done (%s%s), %.0f s, eta %.0f s\n", done,
                pairs.size(), run_name(pairs[r.unit]).c_str(),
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
  // and grid point (the grid keys' columns between algo and seed; none without --grid)
  std::string csv = "algo,";
  for (const std::string& key : grid_keys) csv += key + ",";
  csv += "seed,np_online,offline,prior,wall_seconds\n";
  std::vector<std::string> names{"algo"};
  for (const std::string& key : grid_keys) names.push_back(grid_name(key));
  // a row per (algo, grid point): its cells, then the three protocols' mean +- std
  std::vector<std::vector<std::string>> rows;
  for (std::size_t first = 0; first < pairs.size(); first += seeds.size()) {
    std::vector<double> v[3];
    for (std::size_t i = first; i < first + seeds.size(); ++i) {
      const SweepPair& p = pairs[i];
      const nlohmann::json r = read_results_json(p.dir / "results.json");
      const auto& tr = r.at("test_return");
      const double np = tr.at("np_online"), off = tr.at("offline"), pr = tr.at("prior");
      v[0].push_back(np);
      v[1].push_back(off);
      v[2].push_back(pr);
      csv += p.cfg.algo.name + ",";
      for (const auto& kv : p.point) csv += csv_cell(kv.second) + ",";
      csv += fmt::format("{},{},{},{},{:.1f}\n", p.cfg.util.seed, np, off, pr,
                         r.at("wall_seconds").get<double>());
    }
    std::vector<std::string> row{pairs[first].cfg.algo.name};
    for (const auto& kv : pairs[first].point) row.push_back(grid_value(kv.second));
    for (const auto& values : v) row.push_back(mean_std_cell(values));
    rows.push_back(std::move(row));
  }
  std::printf("\n%s: final test return over %zu seeds (mean +- std, std over seeds with n-1)\n",
              stem.c_str(), seeds.size());
  // without a grid, the table of every earlier sweep: algo in 10 columns, then the protocols
  std::vector<std::size_t> width(names.size(), 10);
  for (std::size_t c = 1; c < names.size(); ++c) {
    width[c] = names[c].size();
    for (const auto& row : rows) width[c] = std::max(width[c], row[c].size());
  }
  auto print_row = [&](const std::vector<std::string>& cells) {
    std::string line;
    for (std::size_t c = 0; c < cells.size(); ++c) {
      if (c < names.size())
        line += fmt::format("{}{:<{}}", c == 0 ? "" : " ", cells[c], width[c]);
      else
        line += fmt::format(" {:>20}", cells[c]);
    }
    std::printf("%s\n", line.c_str());
  };
  std::vector<std::string> header = names;
  for (const char* protocol : {"np_online", "offline", "prior"}) header.emplace_back(protocol);
  print_row(header);
  for (const auto& row : rows) print_row(row);
  write_file_atomic(root / "sweep.csv", csv);
  std::printf("wall %.1f s; per run results in %s/*/results.json, summary in %s\n",
              std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count(),
              root.string().c_str(), (root / "sweep.csv").string().c_str());
  return 0;
}

}  // namespace csro::pipeline
