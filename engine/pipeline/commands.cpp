#include "engine/pipeline/commands.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <optional>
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
  fs::path dir;
};

}  // namespace

// `csro sweep`: one collection in <root>/collect shared by every (algo, seed) run in
// <root>/<stem>-<algo>-seed<S>. A run's bytes do not depend on its thread count or its data.dir
// (neither is in the config hash), so each equals `csro run CONFIG --seed S --set algo.name=A`.
// `configs` holds each run's config as `csro run` would resolve it (algo-major, seed-minor).
int sweep(std::vector<config::Config> configs, const std::string& file, const fs::path& root,
          const std::vector<std::string>& algos, const std::vector<std::int64_t>& seeds, int jobs,
          DirLock::Wait wait) {
  const std::string stem = fs::path(file).stem().string();
  const fs::path cdir = root / "collect";
  const int threads = configs.front().util.threads;
  const int per_job = std::max(1, threads / jobs);
  std::vector<SweepPair> pairs;
  for (config::Config& c : configs) {
    check_runnable(c, file);  // every check before anything is written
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

}  // namespace csro::pipeline
