// Loading, overriding, checking and writing configs (TOML through toml++).
//
// Layers, lowest first: the C++ defaults of schema.hpp < the `base` chain < the file < --set.
// A file may name the file it is laid over with a top-level `base = "defaults.toml"` (a path
// relative to the file's own folder; chains are allowed, cycles are an error). The shipped
// configs/<env>.toml files all say `base = "defaults.toml"`.
//
// Every problem is a csro::Error (exit code 2) naming the file, the line and column (toml++'s
// source_region), the key, the expected form and what was found: a missing file, a TOML syntax
// error, an unknown key (with the closest known key suggested), a wrong type, a value out of
// range, a bad --set, and cross-key checks (e.g. meta_batch <= n_train_tasks).
#pragma once

#include <cstdint>
#include <filesystem>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "engine/config/schema.hpp"

namespace csro::config {

// One `--set key=value`. The value is read as the schema type of the key: integers, floats
// (integers are accepted), true/false, strings (quotes optional) and TOML arrays "[1, 2, 3]".
struct Override {
  std::string key;
  std::string value;
  std::string text;              // the whole "key=value", for messages
  std::string option = "--set";  // the option it came from, for messages ("--grid" of a sweep)
};

// Splits "key=value"; throws csro::Error (exit 2) when there is no '=' or the key is empty.
Override parse_override(std::string_view text);

// Loads `path` over its base chain and the C++ defaults, applies `overrides` in order, resolves
// derived defaults (np_random_steps = -1 -> num_steps_per_eval / 2) and runs the cross-key checks.
Config load_file(const std::filesystem::path& path, std::span<const Override> overrides = {});

// The same for TOML text; `source_name` is used in messages and `base` paths are relative to
// its folder.
Config load_text(std::string_view text, const std::filesystem::path& source_name,
                 std::span<const Override> overrides = {});

// Applies only the C++ defaults, resolution and checks (no file): the built-in configuration.
Config defaults();

// The resolved config as canonical TOML: every key, tables in schema order, floats in shortest
// round-trip form. Loading the text gives back an equal Config.
std::string to_toml(const Config& config);
// What `csro config show` prints and write_resolved writes: a "# csro resolved config, hash <hex>"
// line, then to_toml.
std::string to_resolved_toml(const Config& config);

// FNV-1a 64 of the canonical TOML of the fields that change results (Hash::yes in schema.hpp);
// `tables` restricts it (e.g. {"env", "collect", "data"} for a dataset), empty = every table.
std::uint64_t hash(const Config& config, std::span<const std::string_view> tables = {});
std::string hash_hex(const Config& config, std::span<const std::string_view> tables = {});

// Writes "<run_dir>/config.toml" (to_resolved_toml) via write_file_atomic,
// creating run_dir if needed; returns the path. Failures are csro::Error with exit code 1.
std::filesystem::path write_resolved(const Config& config, const std::filesystem::path& run_dir);

// Every schema key ("algo.meta_batch", ...) in file order.
std::vector<std::string> all_keys();

// The known key closest to `key` (edit distance, or the same name in another table), or "" when
// nothing is close enough to be a likely typo.
std::string closest_key(std::string_view key);

}  // namespace csro::config
