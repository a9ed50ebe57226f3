#include "engine/pipeline/run_dir.hpp"

#include <cstdio>
#include <fstream>
#include <string>

#include <fmt/format.h>

#include "engine/core/atomic_file.hpp"
#include "engine/core/dir_lock.hpp"
#include "engine/core/error.hpp"
#include "engine/core/json_text.hpp"
#include "engine/core/text_file.hpp"
#include "engine/dist/world.hpp"

namespace csro::pipeline {

namespace fs = std::filesystem;

std::string job_note(bool spread) {
  return spread ? fmt::format(" (rank 0 of an MPI job of {} ranks)", dist::world().size)
                : std::string();
}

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

}  // namespace csro::pipeline
