// `csro report DIR... [--out REPORT_DIR]`: report.md with tables and gnuplot figures (PNG) from
// finished run directories. Each DIR is a run directory or is searched recursively for them (what
// `csro sweep` writes: <out>/<config-stem>-<algo>-seed<S>/). The report goes to REPORT_DIR,
// default report/ under the first DIR. Reads no config of its own: each run's config.toml tells
// the runs of a grid apart and names the collection (data.dir) whose behaviour data the report's
// "Data" sections show.
#include <cstdio>
#include <filesystem>
#include <memory>
#include <string>
#include <vector>

#include <fmt/format.h>

#include "engine/app/commands.hpp"
#include "engine/core/error.hpp"
#include "engine/report/data_diag.hpp"
#include "engine/report/report.hpp"
#include "engine/report/run_data.hpp"

namespace csro::app {

void add_report_command(CLI::App& root, Globals& globals, std::vector<Command>& out) {
  auto* cmd = root.add_subcommand(
      "report",
      "write report.md with tables and PNG figures (gnuplot) from finished run directories");
  cmd->fallthrough();
  cmd->footer(
      "Each DIR is a run directory (with results.json) or a directory searched recursively for run "
      "directories. Runs are grouped by env, algo and the config keys their runs differ in (a "
      "grid sweep); seeds are the repeats. Each env's Data section shows the collection's "
      "behaviour return per label (data.dir of the runs' config.toml, relative to the directory "
      "the runs were made in, or beside the runs). Writes report.md, the figures and meter.csv "
      "(the context-shift meter). Needs gnuplot (Debian: gnuplot-nox).");
  auto dirs = std::make_shared<std::vector<std::string>>();
  auto report_dir = std::make_shared<std::string>();
  cmd->add_option("dirs", *dirs, "run directories or directories holding them")->required();
  CLI::Option* out_opt = cmd->add_option("--out", *report_dir,
                                         "report directory (default: report/ under the first DIR)");
  out.push_back(
      {cmd, [&globals, dirs, report_dir, out_opt]() -> int {
         // --out is this command's own option; given before `report` the global one
         // takes it, which means the same here
         Globals others = globals;
         others.out_opt = nullptr;
         others.reject_config_options("report");
         const bool global_out = globals.out_opt != nullptr && globals.out_opt->count() > 0;
         std::filesystem::path dest;
         if (out_opt->count() > 0)
           dest = *report_dir;
         else if (global_out)
           dest = globals.out;
         const std::string gnuplot = report::find_gnuplot();  // before any work

         std::vector<std::filesystem::path> inputs(dirs->begin(), dirs->end());
         if (dest.empty()) dest = inputs.front() / "report";
         std::vector<report::Run> runs;
         std::vector<std::filesystem::path> unfinished;
         for (const auto& dir : report::find_run_dirs(inputs, &unfinished))
           runs.push_back(report::load_run(dir));
         if (runs.empty())
           throw Error({.file = inputs.front().string(),
                        .expected = "a finished run (with results.json) below it",
                        .found = fmt::format("{} unfinished run director{}", unfinished.size(),
                                             unfinished.size() == 1 ? "y" : "ies")});
         const report::ReportFiles files =
             report::build_report(runs, report::load_collections(runs), unfinished);
         std::vector<std::string> warnings;
         report::render_report(files, dest, gnuplot, &warnings, globals.lock_wait());
         for (const std::string& n : files.notes)
           std::fprintf(stderr, "csro: note: %s\n", n.c_str());
         for (const std::string& w : warnings)
           std::fprintf(stderr, "csro: gnuplot said: %s\n", w.c_str());
         std::printf("csro: report of %zu run%s with %zu figures in %s\n", runs.size(),
                     runs.size() == 1 ? "" : "s", files.figures.size(),
                     (dest / "report.md").string().c_str());
         return 0;
       }});
}

}  // namespace csro::app
