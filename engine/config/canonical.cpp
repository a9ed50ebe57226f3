// config.hpp's writer: the canonical TOML of a Config, its hash and the run's resolved
// config.toml. The text and the hash are pinned by every run directory (a resumed run, a
// dataset's config hash), so their bytes must not change for an existing config.
#include <algorithm>
#include <system_error>
#include <vector>

#include <fmt/format.h>

#include "engine/config/config.hpp"
#include "engine/config/value_text.hpp"
#include "engine/core/atomic_file.hpp"
#include "engine/core/error.hpp"
#include "engine/core/fnv.hpp"

namespace csro::config {
namespace fs = std::filesystem;
namespace {

// Every field in schema order, one [table] block each; `hashed_only` keeps the fields that change
// results (a Hash::unless_default field only when it is not at its default), a non-empty
// `tables` only those tables.
std::string canonical(const Config& config, bool hashed_only,
                      std::span<const std::string_view> tables) {
  // fields_of needs a mutable Config to point into; this copy is only read
  Config copy = config, default_config;
  const std::vector<Field> defaults = fields_of(default_config);
  std::string out;
  std::string_view current;
  const std::vector<Field> fields = fields_of(copy);
  for (std::size_t i = 0; i < fields.size(); ++i) {
    const Field& f = fields[i];
    const std::string_view key = f.key;
    const std::size_t dot = key.find('.');
    const std::string_view table = key.substr(0, dot);
    if (hashed_only && !f.hashed) continue;
    if (hashed_only && f.hashed_unless_default && value_text(f) == value_text(defaults[i]))
      continue;
    if (!tables.empty() && std::find(tables.begin(), tables.end(), table) == tables.end()) continue;
    if (table != current) {
      if (!current.empty()) out += '\n';
      out += fmt::format("[{}]\n", table);
      current = table;
    }
    out += fmt::format("{} = {}\n", key.substr(dot + 1), value_text(f));
  }
  return out;
}

}  // namespace

std::string to_toml(const Config& config) {
  return canonical(config, false, {});
}

std::string to_resolved_toml(const Config& config) {
  return fmt::format("# csro resolved config, hash {}\n{}", hash_hex(config), to_toml(config));
}

std::uint64_t hash(const Config& config, std::span<const std::string_view> tables) {
  return fnv1a64(canonical(config, true, tables));
}

std::string hash_hex(const Config& config, std::span<const std::string_view> tables) {
  return fmt::format("{:016x}", hash(config, tables));
}

fs::path write_resolved(const Config& config, const fs::path& run_dir) {
  std::error_code ec;
  fs::create_directories(run_dir, ec);
  if (ec) {
    ErrorInfo info;
    info.file = run_dir.string();
    info.message = "cannot create the run directory: " + ec.message();
    info.exit_code = 1;
    throw Error(std::move(info));
  }
  const fs::path path = run_dir / "config.toml";
  write_file_atomic(path, to_resolved_toml(config));
  return path;
}

}  // namespace csro::config
