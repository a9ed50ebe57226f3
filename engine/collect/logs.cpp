#include "engine/collect/logs.hpp"

#include <cerrno>
#include <cstdlib>
#include <sstream>
#include <string_view>
#include <system_error>

#include <fmt/format.h>

#include "engine/core/atomic_file.hpp"
#include "engine/core/csv.hpp"
#include "engine/core/error.hpp"
#include "engine/core/fatal.hpp"
#include "engine/core/text_file.hpp"

namespace csro::collect {

namespace fs = std::filesystem;

namespace {

constexpr std::string_view kLogHeader = "task,label,step,det_return,sample_return_mean\n";
// a task log holds a few rows per checkpoint label: far below this
constexpr std::size_t kMaxLogBytes = std::size_t{64} << 20;

// (the size first: a damaged or foreign file of another length is simply rewritten)
bool file_has_bytes(const fs::path& path, const std::string& bytes) {
  std::error_code ec;
  return fs::file_size(path, ec) == bytes.size() && !ec &&
         read_text_file(path, bytes.size(), "collect.csv") == bytes;
}

std::string row_line(const EvalRow& r) {
  return fmt::format("{},{},{},{},{}\n", r.task, r.label, r.step, r.det_return,
                     r.sample_return_mean);
}

}  // namespace

std::string encode_timing(const TaskTiming& t) {
  std::string s = fmt::format("{} {} {} {} {} {} {}", t.task, t.env_steps, t.updates,
                              t.wall_seconds, t.update_seconds, t.update_flops, t.eval_wall.size());
  for (const auto& [label, sec] : t.eval_wall) s += fmt::format(" {} {}", label, sec);
  return s;
}

TaskTiming decode_timing(const std::string& text) {
  TaskTiming t;
  std::istringstream in(text);
  std::size_t n = 0;
  in >> t.task >> t.env_steps >> t.updates >> t.wall_seconds >> t.update_seconds >>
      t.update_flops >> n;
  for (std::size_t i = 0; i < n && in; ++i) {
    std::int64_t label = 0;
    double sec = 0.0;
    in >> label >> sec;
    t.eval_wall.emplace_back(label, sec);
  }
  CSRO_ASSERT(!in.fail());  // encode_timing wrote it
  return t;
}

void write_task_log(const fs::path& path, std::span<const EvalRow> rows) {
  std::string text(kLogHeader);
  for (const EvalRow& r : rows) text += row_line(r);
  write_file_atomic(path, text);
}

std::vector<EvalRow> read_task_log(const fs::path& path, int task) {
  const std::string file = path.string();
  auto bad = [&](int line, const std::string& what) {
    ErrorInfo e;
    e.file = file;
    e.line = line;
    e.key = "task log";
    e.expected = std::string(kLogHeader.substr(0, kLogHeader.size() - 1)) + " rows of task " +
                 std::to_string(task);
    e.found = what;
    throw Error(e);
  };
  const CsvTable log = parse_csv(read_text_file(path, kMaxLogBytes, "a task log"), file);
  if (log.header.empty()) bad(0, "an empty file");
  const std::string header = join_csv_fields(log.header);
  if (header + "\n" != kLogHeader) bad(log.header_line, header);
  std::vector<EvalRow> rows;
  for (const CsvRow& row : log.rows) {
    const std::vector<std::string>& f = row.fields;
    EvalRow r;
    char* end = nullptr;
    errno = 0;
    r.task = static_cast<int>(std::strtol(f[0].c_str(), &end, 10));
    r.label = std::strtoll(f[1].c_str(), &end, 10);
    r.step = std::strtoll(f[2].c_str(), &end, 10);
    r.det_return = std::strtod(f[3].c_str(), &end);
    r.sample_return_mean = std::strtod(f[4].c_str(), &end);
    // exactly as the writer prints it, so collect.csv gathered from the logs keeps its bytes
    const std::string line = join_csv_fields(f);
    if (errno != 0 || r.task != task || row_line(r) != line + "\n") bad(row.line, line);
    rows.push_back(r);
  }
  return rows;
}

void write_logs(const fs::path& run_dir, const Result& result) {
  std::string text(kLogHeader);
  for (const EvalRow& r : result.rows) text += row_line(r);
  const fs::path log = run_dir / "collect.csv";
  if (!result.timing.empty() || !file_has_bytes(log, text)) write_file_atomic(log, text);

  // wall-clock figures: not deterministic, kept apart from collect.csv; a call that collected
  // nothing keeps the figures of the one that did
  if (result.timing.empty()) return;
  std::string t =
      "task,label,wall_seconds,env_steps,updates,update_seconds,update_gflop,update_gflops,"
      "env_steps_per_second,updates_per_second\n";
  for (const TaskTiming& k : result.timing) {
    for (const auto& [label, sec] : k.eval_wall)
      t += fmt::format("{},{},{:.3f},,,,,,,\n", k.task, label, sec);
    const double gflop = k.update_flops * 1e-9;
    t += fmt::format("{},total,{:.3f},{},{},{:.3f},{:.3f},{:.3f},{:.1f},{:.1f}\n", k.task,
                     k.wall_seconds, k.env_steps, k.updates, k.update_seconds, gflop,
                     k.update_seconds > 0 ? gflop / k.update_seconds : 0.0,
                     k.wall_seconds > 0 ? k.env_steps / k.wall_seconds : 0.0,
                     k.update_seconds > 0 ? k.updates / k.update_seconds : 0.0);
  }
  t += fmt::format("all,total,{:.3f},{},{},{:.3f},{:.3f},{:.3f},{:.1f},{:.1f}\n",
                   result.wall_seconds, result.env_steps, result.updates, result.update_seconds,
                   result.update_flops * 1e-9, result.update_gflops(),
                   result.wall_seconds > 0 ? result.env_steps / result.wall_seconds : 0.0,
                   result.update_seconds > 0 ? result.updates / result.update_seconds : 0.0);
  write_file_atomic(run_dir / "collect_timing.csv", t);
}

}  // namespace csro::collect
