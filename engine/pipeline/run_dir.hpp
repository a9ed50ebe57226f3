// The rules of a run directory that every pipeline command shares: it belongs to one config
// (config.toml's hash), a finished run is described by its results.json, and in an MPI job every
// rank must see rank 0's directory.
#pragma once

#include <filesystem>
#include <string>

#include <nlohmann/json.hpp>

#include "engine/config/config.hpp"

namespace csro::pipeline {

// What a lock holder adds to its line in an MPI job, so a refused second process sees it.
std::string job_note(bool spread);

// Throws when `dir` holds a run of another config. Only reads.
void check_run_dir_owner(const config::Config& cfg, const std::filesystem::path& dir);

// Before a run (or collection) starts writing into its directory; the caller holds its DirLock:
// writes config.toml and removes the temporaries a killed run left.
void prepare_run_dir(const config::Config& cfg, const std::filesystem::path& dir);

// A finished run's results.json (bounded read, one error naming the file when damaged).
nlohmann::json read_results_json(const std::filesystem::path& path);

// The final table of a run, from its results.json.
void print_results_table(const nlohmann::json& results, const std::filesystem::path& results_file,
                         int num_evals);

// In an MPI job: throws on any rank that does not see the lock file rank 0 wrote in `dir`.
void check_dir_is_shared(const std::filesystem::path& dir);

}  // namespace csro::pipeline
