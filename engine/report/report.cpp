#include "engine/report/report.hpp"

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <fcntl.h>
#include <fstream>
#include <iterator>
#include <spawn.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <system_error>
#include <unistd.h>

#include <fmt/format.h>

#include "engine/core/atomic_file.hpp"
#include "engine/core/dir_lock.hpp"
#include "engine/core/error.hpp"
#include "engine/report/aggregate.hpp"
#include "envs/robots.hpp"

extern char** environ;

namespace csro::report {
namespace {

namespace fs = std::filesystem;

// rounding to the printed precision must not print "-0.000"
std::string fixed3(double x) {
  return fmt::format("{:.3f}", std::abs(x) < 0.0005 ? 0.0 : x);
}

std::string pm(const MeanStd& m) {
  if (m.n <= 1) return fixed3(m.mean) + " ± 0 (n=1)";
  return fixed3(m.mean) + " ± " + fixed3(m.std);
}

std::string cell(std::string s) {
  std::string out;
  for (char c : s) {
    if (c == '|') out += '\\';
    out += c;
  }
  return out;
}

std::string params_text(const std::vector<double>& p) {
  std::string s = "(";
  for (std::size_t i = 0; i < p.size(); ++i) s += fmt::format("{}{:.3f}", i ? ", " : "", p[i]);
  return s + ")";
}

void env_section(std::string& md, const std::string& env, const std::vector<const Group*>& groups,
                 std::vector<Figure>& figures, std::vector<std::string>& notes, int& figure_no) {
  md += fmt::format("\n## {}\n\n### Final test return\n\n", env);
  md +=
      "| group | seeds | last iteration | np_online | offline | prior | gap offline − np_online "
      "|\n";
  md += "|---|---:|---:|---:|---:|---:|---:|\n";
  std::vector<Summary> sums;
  for (const Group* g : groups) {
    const Summary s = summarize(*g);
    const std::string it = s.iteration_min == s.iteration_max
                               ? fmt::format("{}", s.iteration_max)
                               : fmt::format("{}–{}", s.iteration_min, s.iteration_max);
    md +=
        fmt::format("| {} | {} | {} | {} | {} | {} | {} |\n", cell(g->label), s.n, it,
                    pm(s.final[kNpOnline]), pm(s.final[kOffline]), pm(s.final[kPrior]), pm(s.gap));
    sums.push_back(s);
  }
  md +=
      "\nTest return at the last evaluation (results.json `test_return`: the mean over test tasks "
      "of each "
      "evaluation run's last-episode return), mean ± sample std over seeds. The gap is offline − "
      "np_online "
      "per seed, then mean ± std over seeds: above 0, the agent does better with context from the "
      "offline "
      "dataset than with the context it collects itself (context shift).\n";

  // per-task means, when every run of the env has the same test tasks
  std::vector<int> tasks;
  for (const TaskResult& t : groups.front()->runs.front()->results.per_task)
    tasks.push_back(t.task);
  bool same = true;
  for (const Group* g : groups)
    for (const Run* r : g->runs) {
      std::vector<int> mine;
      for (const TaskResult& t : r->results.per_task) mine.push_back(t.task);
      same = same && mine == tasks;
    }
  if (same) {
    md += "\n### Final test return per test task (mean over seeds)\n\n| task | task parameters |";
    std::string rule = "|---:|---|";
    for (const Group* g : groups) {
      md += fmt::format(" {} np_online | {} offline |", cell(g->label), cell(g->label));
      rule += "---:|---:|";
    }
    md += "\n" + rule + "\n";
    for (std::size_t i = 0; i < tasks.size(); ++i) {
      const auto& params = groups.front()->runs.front()->results.per_task[i].params;
      md += fmt::format("| {} | {} |", tasks[i],
                        params.empty() ? std::string("—") : params_text(params));
      for (const Group* g : groups) {
        double np = 0, off = 0;
        for (const Run* r : g->runs) {
          np += r->results.per_task[i].ret[kNpOnline];
          off += r->results.per_task[i].ret[kOffline];
        }
        const double n = static_cast<double>(g->runs.size());
        md += fmt::format(" {} | {} |", fixed3(np / n), fixed3(off / n));
      }
      md += "\n";
    }
  }

  md += "\n### Wall time per stage\n\n";
  std::vector<std::string> stages;
  for (const Summary& s : sums)
    for (const auto& [name, m] : s.stages)
      if (std::find(stages.begin(), stages.end(), name) == stages.end()) stages.push_back(name);
  md += "| group | seeds |";
  std::string rule = "|---|---:|";
  for (const std::string& st : stages) {
    md += fmt::format(" {} [s] |", cell(st));
    rule += "---:|";
  }
  md += " total [s] |\n" + rule + "---:|\n";
  for (std::size_t a = 0; a < groups.size(); ++a) {
    md += fmt::format("| {} | {} |", cell(groups[a]->label), sums[a].n);
    for (const std::string& st : stages) {
      std::string v = "—";
      for (const auto& [name, m] : sums[a].stages)
        if (name == st) v = fmt::format("{:.1f}", m.mean);
      md += " " + v + " |";
    }
    md += fmt::format(" {:.1f} |\n", sums[a].wall.mean);
  }
  md +=
      "\nMean over seeds of results.json `stage_seconds` and `wall_seconds` (wall-clock time of "
      "`csro run`; "
      "a resumed run counts only its last invocation).\n";

  std::vector<Figure> mine;
  mine.push_back(curves_figure(env, groups));
  mine.push_back(shift_figure(env, groups));
  if (const envs::RobotInfo* robot = envs::find_robot(env); robot && robot->context_figure) {
    Figure c = context_figure(groups);
    if (!c.stem.empty())
      mine.push_back(std::move(c));
    else {
      const std::string why =
          "no point-robot context figure: no run has trajectories.jsonl (runs older than the "
          "context traces)";
      md += "\nNo" + why.substr(2) + ".\n";
      notes.push_back(why);  // said on the terminal too: a figure fewer is easy to miss
    }
  }
  mine.push_back(latent_figure(env, groups));
  md += "\n### Figures\n";
  for (Figure& f : mine) {
    ++figure_no;
    md += fmt::format(
        "\n![Figure {}]({}.png)\n\n*Figure {}.* {} (Data: `{}.dat`, script: `{}.gp`.)\n", figure_no,
        f.stem, figure_no, f.caption, f.stem, f.stem);
    figures.push_back(std::move(f));
  }
}

std::string read_bytes(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  return std::string(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
}

// a private directory (under `parent`) that is removed, with what it holds, when the scope ends
class Staging {
 public:
  explicit Staging(const fs::path& parent) {
    std::string tmpl = (parent / ".csro-report-XXXXXX").string();
    if (::mkdtemp(tmpl.data()) == nullptr)
      throw Error(
          {.file = tmpl,
           .message = std::string("cannot create a temporary directory: ") + std::strerror(errno),
           .exit_code = 1});
    path_ = tmpl;
  }
  ~Staging() {
    std::error_code ec;
    fs::remove_all(path_, ec);
  }
  Staging(const Staging&) = delete;
  Staging& operator=(const Staging&) = delete;
  const fs::path& path() const { return path_; }

 private:
  fs::path path_;
};

// gnuplot quotes: inside '...' a quote is written twice
std::string single_quoted(const std::string& s) {
  std::string out = "'";
  for (char c : s) out += c == '\'' ? std::string("''") : std::string(1, c);
  return out + "'";
}

// Runs `gnuplot -d -e "cd '<dir>'" <script>` without a shell; returns what it printed on stderr.
std::string run_gnuplot(const std::string& gnuplot, const fs::path& dir, const std::string& stem) {
  const std::string script = (dir / (stem + ".gp")).string(),
                    err_file = (dir / (stem + ".err")).string();
  const std::string cd = "cd " + single_quoted(dir.string());
  posix_spawn_file_actions_t actions;
  posix_spawn_file_actions_init(&actions);
  posix_spawn_file_actions_addopen(&actions, 0, "/dev/null", O_RDONLY, 0);
  posix_spawn_file_actions_addopen(&actions, 1, "/dev/null", O_WRONLY, 0);
  posix_spawn_file_actions_addopen(&actions, 2, err_file.c_str(), O_WRONLY | O_CREAT | O_TRUNC,
                                   0644);
  std::vector<std::string> args = {gnuplot, "-d", "-e", cd, script};
  std::vector<char*> argv;
  for (std::string& a : args) argv.push_back(a.data());
  argv.push_back(nullptr);
  pid_t pid = 0;
  const int rc = ::posix_spawn(&pid, gnuplot.c_str(), &actions, nullptr, argv.data(), environ);
  posix_spawn_file_actions_destroy(&actions);
  if (rc != 0)
    throw Error({.file = gnuplot,
                 .message = std::string("cannot start gnuplot: ") + std::strerror(rc),
                 .exit_code = 1});
  int status = 0;
  while (::waitpid(pid, &status, 0) < 0)
    if (errno != EINTR)
      throw Error({.file = gnuplot,
                   .message = std::string("waiting for gnuplot: ") + std::strerror(errno),
                   .exit_code = 1});
  std::string err = read_bytes(err_file);
  while (!err.empty() && (err.back() == '\n' || err.back() == ' ')) err.pop_back();
  if (!WIFEXITED(status) || WEXITSTATUS(status) != 0)
    throw Error({.file = stem + ".gp",
                 .message = fmt::format("gnuplot ({}) failed with {} {}: {}", gnuplot,
                                        WIFEXITED(status) ? "exit code" : "signal",
                                        WIFEXITED(status) ? WEXITSTATUS(status) : WTERMSIG(status),
                                        err.empty() ? std::string("(no message)") : err),
                 .exit_code = 1});
  return err;
}

}  // namespace

ReportFiles build_report(const std::vector<Run>& runs) {
  const std::vector<Group> groups = group_runs(runs);
  ReportFiles out;
  std::string& md = out.markdown;
  md += "# CSRO report\n\n";
  md += fmt::format(
      "Made by `csro report` from {} run{}. Runs are grouped by env, algo and the config keys in "
      "which that env and algo's runs differ (a grid sweep's points, e.g. `csro "
      "club_loss_weight=5`; read from each run's config.toml, the seed and the keys that cannot "
      "change results left out); the seeds are the repeats. "
      "Statistics over seeds are the mean ± the sample standard deviation (denominator n − 1); "
      "with one seed "
      "there is no spread and the tables say ± 0 (n=1). Each figure is drawn by gnuplot from the "
      "`.gp` script "
      "and `.dat` data next to this file: run `gnuplot NAME.gp` in this directory to draw it "
      "again.\n",
      runs.size(), runs.size() == 1 ? "" : "s");
  md +=
      "\n## Runs\n\n| directory | env | group | seed | config hash | last iteration | "
      "trajectories.jsonl |\n";
  md += "|---|---|---|---:|---|---:|---|\n";
  for (const Group& g : groups)
    for (const Run* r : g.runs)
      md += fmt::format("| `{}` | {} | {} | {} | `{}` | {} | {} |\n", cell(r->dir.string()),
                        cell(g.env), cell(g.label), r->results.seed, cell(r->results.config_hash),
                        r->results.iteration, r->has_traces ? "yes" : "no");
  int figure_no = 0;
  for (const auto& [env, gs] : by_env(groups))
    env_section(md, env, gs, out.figures, out.notes, figure_no);
  return out;
}

std::string find_gnuplot() {
  const char* path = std::getenv("PATH");
  std::string dirs = path != nullptr ? path : "";
  std::size_t start = 0;
  while (start <= dirs.size()) {
    std::size_t end = dirs.find(':', start);
    if (end == std::string::npos) end = dirs.size();
    const std::string dir = end > start ? dirs.substr(start, end - start) : ".";
    const std::string candidate = dir + "/gnuplot";
    struct stat st {};
    if (::stat(candidate.c_str(), &st) == 0 && S_ISREG(st.st_mode) &&
        ::access(candidate.c_str(), X_OK) == 0)
      return candidate;
    start = end + 1;
  }
  throw Error(
      {.expected = "a gnuplot executable on PATH",
       .found = "none",
       .message =
           "csro report draws its figures with gnuplot, which is not installed: install the Debian "
           "package gnuplot-nox (apt-get install gnuplot-nox)",
       .exit_code = 1});
}

void render_report(const ReportFiles& files, const fs::path& out_dir, const std::string& gnuplot,
                   std::vector<std::string>* warnings, DirLock::Wait wait) {
  const Staging stage(fs::temp_directory_path());
  std::vector<std::string> pngs;
  for (const Figure& f : files.figures) {
    write_file_atomic(stage.path() / (f.stem + ".dat"), f.data);
    write_file_atomic(stage.path() / (f.stem + ".gp"), f.script);
    const std::string said = run_gnuplot(gnuplot, stage.path(), f.stem);
    if (!said.empty() && warnings != nullptr) warnings->push_back(f.stem + ".gp: " + said);
    std::string png = read_bytes(stage.path() / (f.stem + ".png"));
    static constexpr std::string_view kSignature = "\x89PNG\r\n\x1a\n";
    if (png.size() <= kSignature.size() ||
        std::string_view(png).substr(0, kSignature.size()) != kSignature)
      throw Error({.file = f.stem + ".png",
                   .expected = "a PNG image written by gnuplot",
                   .found = png.empty() ? "no file or an empty one" : "another kind of file",
                   .message = said,
                   .exit_code = 1});
    pngs.push_back(std::move(png));
  }

  // Every file goes into a staging directory inside out_dir first (same filesystem), then is
  // renamed into place, report.md last: a full disk fails while staging and leaves out_dir as
  // it was (or, when this call created it, not there at all).
  std::error_code ec;
  const bool existed = fs::exists(out_dir, ec);
  try {
    const DirLock lock(out_dir, "csro report", wait);
    const Staging out_stage(out_dir);
    std::vector<std::string> names;
    for (std::size_t i = 0; i < files.figures.size(); ++i) {
      const Figure& f = files.figures[i];
      for (const auto& [ext, bytes] : {std::pair<const char*, const std::string*>{".dat", &f.data},
                                       {".gp", &f.script},
                                       {".png", &pngs[i]}}) {
        names.push_back(f.stem + ext);
        write_file_atomic(out_stage.path() / names.back(), *bytes);
      }
    }
    names.push_back("report.md");  // last: its presence means complete
    write_file_atomic(out_stage.path() / names.back(), files.markdown);
    for (const std::string& name : names)
      if (std::rename((out_stage.path() / name).c_str(), (out_dir / name).c_str()) != 0)
        throw Error({.file = (out_dir / name).string(),
                     .message = std::string("cannot rename the report file into place: ") +
                                std::strerror(errno),
                     .exit_code = 1});
  } catch (...) {
    if (!existed) fs::remove_all(out_dir, ec);
    throw;
  }
}

}  // namespace csro::report
