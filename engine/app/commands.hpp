// The subcommands of `csro`. Each one is a function that adds its CLI::App under the root and
// registers what to run when it is the one chosen; cli.cpp calls them in order.
//
// Extension point: `run`, `collect`, `train`, `eval` and `report` join here the same way (an
// add_<name>_command that uses `Globals::resolve_config` for its config file); only commands
// that do real work are registered.
#pragma once

#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include <CLI/CLI.hpp>

#include "engine/config/config.hpp"
#include "engine/core/dir_lock.hpp"

namespace csro::app {

// Options every subcommand accepts (given before or after the subcommand name).
struct Globals {
  int threads = 2;
  std::int64_t seed = 0;
  std::string out;
  std::string kernels;
  std::vector<std::string> sets;
  // applied after the --set ones: a sweep's grid point (each Override's option is "--grid")
  std::vector<config::Override> grid_point;
  bool wait_lock = false;  // --wait-lock: wait for another process holding the directory
  // the CLI11 options, to tell "given" from "left at its default"
  CLI::Option* threads_opt = nullptr;
  CLI::Option* seed_opt = nullptr;
  CLI::Option* out_opt = nullptr;
  CLI::Option* sets_opt = nullptr;

  // Loads `file` with the --set overrides and the grid point, then --threads/--seed/--out as
  // overrides of util.threads/util.seed/util.out_dir (so they win over --set).
  config::Config resolve_config(const std::string& file) const;
  // For commands that read no config: --set, --seed and --out would be silently ignored, so
  // they are a usage error (csro::Error, exit 2) naming the command.
  void reject_config_options(std::string_view command) const;
  DirLock::Wait lock_wait() const { return wait_lock ? DirLock::Wait::yes : DirLock::Wait::no; }
};

// What the chosen subcommand runs; returns the process exit code.
using Action = std::function<int()>;

struct Command {
  CLI::App* app;
  Action action;
};

void add_config_command(CLI::App& root, Globals& globals, std::vector<Command>& out);
void add_kernels_command(CLI::App& root, Globals& globals, std::vector<Command>& out);
void add_run_command(CLI::App& root, Globals& globals, std::vector<Command>& out);
void add_report_command(CLI::App& root, Globals& globals, std::vector<Command>& out);
void add_compare_command(CLI::App& root, Globals& globals, std::vector<Command>& out);

}  // namespace csro::app
