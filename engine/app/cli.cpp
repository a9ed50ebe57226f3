#include "engine/app/cli.hpp"

#include <algorithm>
#include <cstdio>
#include <exception>
#include <optional>

#include <CLI/CLI.hpp>
#include <fmt/format.h>

#include "engine/app/commands.hpp"
#include "engine/core/error.hpp"
#include "engine/dist/world.hpp"
#include "kernels/kernels.hpp"

namespace csro::app {
namespace {

// Messages go out on one line, whatever a library put in them.
std::string one_line(std::string s) {
  std::replace(s.begin(), s.end(), '\n', ' ');
  return s;
}

// In an MPI job every rank's stderr reaches one terminal: the prefix says whose line it is.
std::string prefix() {
  return dist::distributed() ? fmt::format("csro[rank {}]", dist::world().rank)
                             : std::string("csro");
}

void print_error(const std::string& message) {
  std::fprintf(stderr, "%s: error: %s\n", prefix().c_str(), one_line(message).c_str());
}

[[noreturn]] void usage_error(std::string message, std::string expected, std::string found) {
  ErrorInfo info;
  info.message = std::move(message);
  info.expected = std::move(expected);
  info.found = std::move(found);
  info.exit_code = 2;
  throw Error(std::move(info));
}

void select_kernels(const std::string& text) {
  namespace k = csro::kernels;
  k::Variant v{};
  if (!k::parse_variant(text, v))
    usage_error("--kernels: unknown variant", "ref, avx2 or avx512", text);
  if (!k::select(v))
    usage_error(fmt::format("--kernels: variant '{}' is not available here (not compiled in, or "
                            "this CPU cannot run it; see csro kernels)",
                            text),
                "", "");
}

// Reports the first argument nobody took: an unknown subcommand (with the known ones) at the
// level the parse reached, or an unknown option.
int unexpected(CLI::App& root) {
  const std::string arg = root.remaining().front();
  CLI::App* level = &root;
  std::string path = "csro";
  for (bool deeper = true; deeper;) {
    deeper = false;
    for (CLI::App* sub : level->get_subcommands({}))
      if (sub->parsed()) {
        level = sub;
        path += " " + sub->get_name();
        deeper = true;
        break;
      }
  }
  const auto subs = level->get_subcommands({});
  if (!arg.empty() && arg[0] != '-' && !subs.empty()) {
    std::string known;
    for (const CLI::App* sub : subs) known += (known.empty() ? "" : ", ") + sub->get_name();
    print_error(
        fmt::format("unknown subcommand '{}' for '{}'; expected one of: {}", arg, path, known));
  } else {
    print_error(
        fmt::format("unexpected argument '{}' for '{}' (see '{} --help')", arg, path, path));
  }
  return 2;
}

int run(int argc, char** argv) {
  CLI::App root{"csro: offline meta-RL with Context Shift Reduction (CSRO)", "csro"};
  root.require_subcommand(1);
  root.footer("Exit codes: 0 ok, 1 runtime failure (I/O), 2 bad input or usage.");

  Globals g;
  g.threads_opt =
      root.add_option("--threads", g.threads, "worker threads (default: util.threads, 2)")
          ->check(CLI::Range(1, 64));
  // CLI11's NonNegativeNumber would print its range as [0 - 1.8e308] written out in 300 digits
  const CLI::Validator seed_check(
      [](const std::string& text) {
        return !text.empty() && text[0] != '-' ? std::string()
                                               : "expected a seed: an integer >= 0, found " + text;
      },
      "INT>=0", "seed");
  g.seed_opt =
      root.add_option("--seed", g.seed, "root RNG seed (default: util.seed)")->check(seed_check);
  g.out_opt = root.add_option("--out", g.out, "run directory (default: util.out_dir)");
  root.add_flag(
      "--wait-lock", g.wait_lock,
      "if another csro process holds the output directory, wait for it instead of failing");
  root.add_option("--kernels", g.kernels,
                  "kernel variant: ref, avx2 or avx512 (default: best available)");
  g.sets_opt = root.add_option("--set", g.sets,
                               "override a config key: --set algo.meta_batch=8 (repeatable)")
                   ->expected(1)
                   ->take_all();

  std::vector<Command> commands;
  add_config_command(root, g, commands);
  add_kernels_command(root, g, commands);
  add_run_command(root, g, commands);
  add_report_command(root, g, commands);
  add_compare_command(root, g, commands);

  // extras are collected rather than rejected, so an unknown subcommand or flag gets a message
  // that names it (CLI11 alone would say "A subcommand is required")
  root.allow_extras();
  try {
    root.parse(argc, argv);
    if (!root.remaining().empty()) return unexpected(root);
  } catch (const CLI::CallForHelp& e) {
    return root.exit(e);  // help text on stdout, exit 0
  } catch (const CLI::CallForAllHelp& e) {
    return root.exit(e);
  } catch (const CLI::ParseError& e) {
    if (!root.remaining().empty()) return unexpected(root);
    print_error(fmt::format("{} (see 'csro --help' or 'csro <subcommand> --help')", e.what()));
    return 2;
  }

  if (!g.kernels.empty()) select_kernels(g.kernels);
  for (const Command& c : commands)
    if (c.app->parsed()) return c.action();
  print_error("no subcommand chosen (run 'csro --help')");
  return 2;
}

}  // namespace

config::Config Globals::resolve_config(const std::string& file) const {
  std::vector<config::Override> overrides;
  for (const std::string& s : sets) overrides.push_back(config::parse_override(s));
  overrides.insert(overrides.end(), grid_point.begin(), grid_point.end());
  if (threads_opt != nullptr && threads_opt->count() > 0)
    overrides.push_back({"util.threads", std::to_string(threads),
                         fmt::format("util.threads={} (--threads)", threads)});
  if (seed_opt != nullptr && seed_opt->count() > 0)
    overrides.push_back(
        {"util.seed", std::to_string(seed), fmt::format("util.seed={} (--seed)", seed)});
  if (out_opt != nullptr && out_opt->count() > 0)
    overrides.push_back({"util.out_dir", out, fmt::format("util.out_dir={} (--out)", out)});
  return config::load_file(file, overrides);
}

void Globals::reject_config_options(std::string_view command) const {
  for (const CLI::Option* o : {sets_opt, seed_opt, out_opt})
    if (o != nullptr && o->count() > 0)
      usage_error(fmt::format("'csro {}' reads no config, so {} would have no effect", command,
                              o->get_name()),
                  "", "");
}

namespace {

// The exit code of an error that ends this rank; in an MPI job, the whole job when the other
// ranks might be waiting for this one in a collective (engine/dist/world.hpp, "Failures").
int fail(const std::string& message, int code) {
  print_error(message);
  if (!dist::exit_is_safe()) {
    std::fflush(stderr);
    dist::abort_job(code);
  }
  return code;
}

int run_guarded(int argc, char** argv) {
  // nothing thrown below reaches the user as an uncaught exception
  try {
    return run(argc, argv);
  } catch (const dist::Stopped& e) {
    // another rank failed and reported it; one note from rank 0 says where
    if (dist::is_root()) std::fprintf(stderr, "%s: %s\n", prefix().c_str(), e.what());
    return e.exit_code();
  } catch (const Error& e) {
    return fail(format_error(e.info()), e.exit_code());
  } catch (const std::exception& e) {
    return fail(e.what(), 1);
  } catch (...) {
    return fail("unknown exception", 1);
  }
}

}  // namespace

int main(int argc, char** argv) {
  std::optional<dist::Session> session;
  try {
    session.emplace(argc, argv);
  } catch (const std::exception& e) {
    print_error(e.what());
    return 2;
  }
  return run_guarded(argc, argv);
}

}  // namespace csro::app
