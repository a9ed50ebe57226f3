// `csro report`: report.md with tables and gnuplot figures from finished run directories.
//
// build_report() is pure (runs and their collections in, text out); render_report() runs gnuplot
// on every figure in a private temporary directory and only when all of them rendered copies the
// .gp, .dat and .png files, the other files (meter.csv) and then report.md into the report
// directory, each with write_file_atomic, so a failure leaves no half report behind.
#pragma once

#include <filesystem>
#include <string>
#include <utility>
#include <vector>

#include "engine/core/dir_lock.hpp"
#include "engine/report/data_diag.hpp"
#include "engine/report/plots.hpp"
#include "engine/report/run_data.hpp"

namespace csro::report {

struct ReportFiles {
  std::string markdown;         // report.md
  std::vector<Figure> figures;  // in the order report.md shows them
  // the other files of the report directory: (name, bytes), e.g. meter.csv
  std::vector<std::pair<std::string, std::string>> files;
  std::vector<std::string> notes;  // what report.md says is missing (a figure left out, and why)
};

// Groups the runs (throws on conflicting runs) and makes report.md, every figure and meter.csv
// (the context-shift meter, meter.hpp, per run and its mean ± std per group). `collections`
// (load_collections(runs)) feed each env's "Data" section; without them it says so.
// `unfinished` (find_run_dirs' directories without results.json) are listed as left out.
ReportFiles build_report(const std::vector<Run>& runs,
                         const std::vector<Collection>& collections = {},
                         const std::vector<std::filesystem::path>& unfinished = {});

// The gnuplot executable on PATH; throws csro::Error naming gnuplot and the Debian package
// gnuplot-nox when there is none.
std::string find_gnuplot();

// Renders every figure with `gnuplot` (a path) and writes the report into `out_dir` (created),
// holding out_dir's DirLock. Throws csro::Error, leaving out_dir as it was, when a figure does not
// render or a file cannot be written (a full disk). What gnuplot printed on stderr without failing
// goes to `warnings` ("NAME.gp: text").
void render_report(const ReportFiles& files, const std::filesystem::path& out_dir,
                   const std::string& gnuplot, std::vector<std::string>* warnings = nullptr,
                   DirLock::Wait wait = DirLock::Wait::no);

}  // namespace csro::report
