#include "engine/collect/paths.hpp"

#include <string>
#include <system_error>

#include <fmt/format.h>

#include "engine/core/atomic_file.hpp"
#include "engine/core/error.hpp"

namespace csro::collect {

namespace fs = std::filesystem;

namespace {

std::string task_name(int task) {
  return fmt::format("task_{:02d}", task);
}

}  // namespace

fs::path collection_dir(const config::Config& cfg, const fs::path& run_dir) {
  return cfg.data.dir.empty() ? run_dir : fs::path(cfg.data.dir);
}

void check_data_dir(const config::Config& cfg) {
  if (cfg.data.dir.empty()) return;
  std::error_code ec;
  const fs::file_status st = fs::status(cfg.data.dir, ec);
  if (fs::exists(st) && !fs::is_directory(st)) {
    ErrorInfo e;
    e.key = "data.dir";
    e.expected = "a directory for the shared collection (or a path where one can be made)";
    e.found = "'" + cfg.data.dir + "', which is not a directory";
    throw Error(e);
  }
}

std::unique_ptr<DirLock> lock_shared_collection(const config::Config& cfg,
                                                const fs::path& run_dir) {
  if (cfg.data.dir.empty()) return nullptr;
  std::error_code ec;
  if (fs::equivalent(cfg.data.dir, run_dir, ec)) return nullptr;  // one directory, one lock
  auto lock =
      std::make_unique<DirLock>(cfg.data.dir, "csro collect into data.dir", DirLock::Wait::yes);
  for (const char* sub : {"", "behavior", "datasets"})
    remove_stale_temporaries(fs::path(cfg.data.dir) / sub);
  return lock;
}

fs::path dataset_dir(const config::Config& cfg, const fs::path& run_dir) {
  return collection_dir(cfg, run_dir) / "datasets";
}

fs::path dataset_path(const config::Config& cfg, const fs::path& run_dir, int task) {
  return dataset_dir(cfg, run_dir) / (task_name(task) + ".h5");
}

fs::path checkpoint_path(const fs::path& run_dir, int task, std::int64_t label) {
  return run_dir / "behavior" / fmt::format("{}_step_{}.ckpt", task_name(task), label);
}

fs::path task_log_path(const fs::path& run_dir, int task) {
  return run_dir / "behavior" / (task_name(task) + ".csv");
}

}  // namespace csro::collect
