#include "engine/report/report.hpp"

#include <algorithm>
#include <array>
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
#include "engine/report/meter.hpp"
#include "engine/report/profile_table.hpp"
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

void add_figure(std::string& md, Figure f, std::vector<Figure>& figures, int& figure_no) {
  ++figure_no;
  md +=
      fmt::format("\n![Figure {}]({}.png)\n\n*Figure {}.* {} (Data: `{}.dat`, script: `{}.gp`.)\n",
                  figure_no, f.stem, figure_no, f.caption, f.stem, f.stem);
  figures.push_back(std::move(f));
}

// a number of the meter with `decimals` after the point ("-0" printed as 0)
std::string meter_number(double x, int decimals) {
  const double half = 0.5 * std::pow(10.0, -decimals);
  return fmt::format("{:.{}f}", std::abs(x) < half ? 0.0 : x, decimals);
}

// mean ± std over the seeds where the measure is defined; "(n=k)" when that is not every seed.
// 3 decimals, fewer for big ratios (mean and std alike).
std::string meter_cell(const MeanStd& m, int seeds) {
  if (m.n == 0) return "–";
  const double big = std::abs(m.mean);
  const int decimals = big >= 1000 ? 0 : big >= 10 ? 2 : 3;
  std::string s = meter_number(m.mean, decimals);
  if (m.n > 1) s += " ± " + meter_number(m.std, decimals);
  if (m.n < seeds || m.n == 1) s += fmt::format(" (n={})", m.n);
  return s;
}

MeanStd defined_mean_std(const std::vector<double>& v) {
  std::vector<double> finite;
  for (double x : v)
    if (std::isfinite(x)) finite.push_back(x);
  return mean_std(finite);
}

// a CSV field, quoted when it holds a comma, a quote or a line break
std::string csv_field(const std::string& s) {
  if (s.find_first_of(",\"\n\r") == std::string::npos) return s;
  std::string out = "\"";
  for (char c : s) out += c == '"' ? std::string("\"\"") : std::string(1, c);
  return out + "\"";
}
std::string csv_value(double x) {
  return std::isfinite(x) ? fmt::format("{:.9g}", x) : std::string();
}

// the meter's measures in table and meter.csv order; leak is per run (protocol "")
constexpr const char* kMeasureNames[] = {"identification", "variance_ratio", "distance_ratio"};
double measure_value(const RunMeter& m, int measure, int protocol) {
  const auto p = static_cast<std::size_t>(protocol);
  switch (measure) {
    case 0:
      return m.identification[p];
    case 1:
      return m.variance_ratio[p];
    default:
      return m.distance_ratio[p];
  }
}

using Meters = std::vector<std::pair<const Run*, RunMeter>>;
const RunMeter& meter_of(const Meters& meters, const Run* r) {
  for (const auto& [run, m] : meters)
    if (run == r) return m;
  throw Error({.message = "internal: a run without its meter"});
}

void meter_section(std::string& md, std::string& csv, const std::vector<const Group*>& groups,
                   const Meters& meters) {
  md += "\n### Context shift\n\n";
  md +=
      "| group | protocol | seeds | task identification | between / within-task variance | "
      "distance to own centroid / centroid spacing | behaviour-policy leak η² |\n";
  md += "|---|---|---:|---:|---:|---:|---:|\n";
  std::vector<std::string> no_probe;
  std::size_t tasks = 0;
  for (const Group* g : groups) {
    const int seeds = static_cast<int>(g->runs.size());
    for (const Run* r : g->runs) {
      tasks = std::max(tasks, r->latents.tasks.size());
      if (!r->has_probe) no_probe.push_back(fmt::format("{} seed {}", g->label, r->results.seed));
    }
    std::vector<double> leak;
    for (const Run* r : g->runs) leak.push_back(meter_of(meters, r).leak);
    const MeanStd leak_ms = defined_mean_std(leak);
    for (int p = 0; p < kNumProtocols; ++p) {
      std::array<MeanStd, 3> ms;
      for (int k = 0; k < 3; ++k) {
        std::vector<double> v;
        for (const Run* r : g->runs) v.push_back(measure_value(meter_of(meters, r), k, p));
        ms[static_cast<std::size_t>(k)] = defined_mean_std(v);
      }
      md += fmt::format("| {} | {} | {} | {} | {} | {} | {} |\n", cell(g->label),
                        kProtocolNames[static_cast<std::size_t>(p)], seeds,
                        meter_cell(ms[0], seeds), meter_cell(ms[1], seeds),
                        meter_cell(ms[2], seeds), p == kOffline ? meter_cell(leak_ms, seeds) : "");
    }
    // meter.csv: every run, then the group's mean, std and n
    const std::string lead =
        csv_field(g->env) + "," + csv_field(g->label) + "," + csv_field(g->algo) + ",";
    for (const Run* r : g->runs) {
      const RunMeter& m = meter_of(meters, r);
      for (int p = 0; p < kNumProtocols; ++p)
        for (int k = 0; k < 3; ++k)
          csv += fmt::format("{}{},{},{},{}\n", lead, r->results.seed,
                             kProtocolNames[static_cast<std::size_t>(p)], kMeasureNames[k],
                             csv_value(measure_value(m, k, p)));
      csv += fmt::format("{}{},,leak,{}\n", lead, r->results.seed, csv_value(m.leak));
    }
    for (int p = 0; p <= kNumProtocols; ++p)
      for (int k = 0; k < (p < kNumProtocols ? 3 : 1); ++k) {
        std::vector<double> v;
        for (const Run* r : g->runs)
          v.push_back(p < kNumProtocols ? measure_value(meter_of(meters, r), k, p)
                                        : meter_of(meters, r).leak);
        const MeanStd m = defined_mean_std(v);
        const std::string proto =
            p < kNumProtocols ? std::string(kProtocolNames[static_cast<std::size_t>(p)]) : "";
        const std::string name = p < kNumProtocols ? kMeasureNames[k] : "leak";
        csv +=
            fmt::format("{}mean,{},{},{}\n", lead, proto, name, m.n > 0 ? csv_value(m.mean) : "");
        csv += fmt::format("{}std,{},{},{}\n", lead, proto, name, m.n > 0 ? csv_value(m.std) : "");
        csv += fmt::format("{}n,{},{},{}\n", lead, proto, name, m.n);
      }
  }
  md += fmt::format(
      "\nThe context-shift meter at the last iteration, mean ± sample std over seeds (n: the "
      "seeds where the measure is defined; –: defined for none). The offline centroid of a test "
      "task is the mean z of contexts drawn from all of its kept offline transitions "
      "(latents.jsonl); a protocol's z is that of the last episode of each evaluation run "
      "(eval.jsonl). Also in `meter.csv` (per seed, and mean, std and n per group).\n"
      "- **task identification**: the share of (test task, evaluation run) whose z is nearer to "
      "its own task's offline centroid than to any other test task's (chance: 1/{} with {} test "
      "tasks). A CSRO that reduces the context shift identifies the task under np_online nearly "
      "as well as under offline, and above FOCAL.\n"
      "- **between / within-task variance**: the variance of the per-task mean z across test tasks "
      "over the mean variance of z across one task's evaluation runs (summed over the latent "
      "dimensions; – with one run per task, algo.num_evals = 1, or no spread within any task). "
      "High: "
      "z says which task it is; "
      "about 1/num_evals or below: z varies as much between runs of one task as between tasks "
      "(exploration noise, not task information).\n"
      "- **distance to own centroid / centroid spacing**: the mean distance from a protocol's z to "
      "its task's offline centroid over the mean distance between two test tasks' centroids; the "
      "np_online row is the context shift in z. Well below 0.5: the z lands on its task; about 1 "
      "or more: it lands anywhere.\n"
      "- **behaviour-policy leak η²** (offline row; per run, not per protocol): with offline "
      "contexts drawn from one behaviour checkpoint label at a time, the share of a task's z "
      "variance that the label explains (between-label over total sum of squares, mean over test "
      "tasks; – with fewer than 2 labels). Near 0: z ignores which policy collected the data "
      "(what CSRO's min-MI term aims at); near 1: z encodes the behaviour policy. Its floor is "
      "not 0: with G labels of K draws each, a z that ignores the label still scores about "
      "(G − 1) / (G K − 1) from the draws' own scatter (0.058 for 14 labels of 16 draws).\n",
      tasks, tasks);
  if (!no_probe.empty()) {
    std::string list;
    for (const std::string& n : no_probe) list += (list.empty() ? "" : ", ") + n;
    md += fmt::format(
        "\nWithout latents.jsonl (runs made before the latent probe), so identification, distance "
        "and leak are – for them: {}.\n",
        list);
  }
}

std::string label_list(const std::vector<std::int64_t>& labels) {
  if (labels.empty()) return "none";
  if (labels.size() >= 3) {
    const std::int64_t step = labels[1] - labels[0];
    bool even = step > 0;
    for (std::size_t i = 1; i < labels.size(); ++i)
      even = even && labels[i] - labels[i - 1] == step;
    if (even)
      return fmt::format("{} labels, {}–{} every {}", labels.size(), labels.front(), labels.back(),
                         step);
  }
  std::string out;
  for (std::int64_t l : labels) out += (out.empty() ? "" : ", ") + std::to_string(l);
  return out;
}

void data_section(std::string& md, const std::string& env,
                  const std::vector<const Collection*>& collections, std::vector<Figure>& figures,
                  std::vector<std::string>& notes, int& figure_no) {
  md += "\n### Data\n";
  if (collections.empty()) {
    md +=
        "\nNo collection was read for these runs (they have no config.toml naming it, or the "
        "report was made without reading the collections).\n";
    return;
  }
  int shown = 0;
  for (const Collection* c : collections) {
    std::string used;
    if (c->runs.size() > 3)
      used = fmt::format("{} runs (`{}`, ...)", c->runs.size(), c->runs.front().string());
    else
      for (const auto& r : c->runs) used += (used.empty() ? "`" : ", `") + r.string() + "`";
    if (!c->found) {
      std::string tried;
      for (const auto& t : c->tried) tried += (tried.empty() ? "`" : ", `") + t.string() + "`";
      if (c->data_dir.empty())
        md += fmt::format(
            "\nNo behaviour data for {}: its collection is the run directory itself (data.dir = "
            "\"\"), which has no collect.csv.\n",
            used);
      else
        md += fmt::format(
            "\nThe collection of {} (data.dir `{}`) was not found: no collect.csv in {}.{}\n", used,
            c->data_dir, tried,
            fs::path(c->data_dir).is_relative()
                ? " data.dir is relative to the directory the runs were made in: run `csro "
                  "report` from there to see the behaviour data."
                : "");
      notes.push_back(fmt::format("{}: the collection {} was not found (tried {})", env,
                                  c->dir.string(), tried));
      continue;
    }
    std::vector<int> tasks;
    for (const BehaviourReturn& r : c->returns)
      if (std::find(tasks.begin(), tasks.end(), r.task) == tasks.end()) tasks.push_back(r.task);
    const std::vector<LabelReturn> returns = label_returns(c->returns);
    md += fmt::format(
        "\nCollection `{}`, used by {}: {} tasks, {} behaviour labels in collect.csv. "
        "`data.train_epoch` keeps {}; `data.eval_epoch` keeps {}.\n",
        c->dir.string(), used, tasks.size(), returns.size(), label_list(c->train_labels),
        label_list(c->eval_labels));
    const bool align = c->planar && !c->alignment.empty();
    std::vector<LabelAlignment> al;
    if (align) al = label_alignment(c->alignment);
    md += "\n| label | kept | return, deterministic | return, stochastic |";
    std::string rule = "\n|---:|---|---:|---:|";
    if (align) {
      md += fmt::format(" cos(a, goal − s) | cos, \\|s\\| < {} | transitions with \\|s\\| < {} |",
                        kNearRadius, kNearRadius);
      rule += "---:|---:|---:|";
    }
    md += rule + "\n";
    for (const LabelReturn& r : returns) {
      const bool train = std::find(c->train_labels.begin(), c->train_labels.end(), r.label) !=
                         c->train_labels.end();
      const bool eval =
          std::find(c->eval_labels.begin(), c->eval_labels.end(), r.label) != c->eval_labels.end();
      const std::string kept = train && eval ? "train, test" : train ? "train" : eval ? "test" : "";
      auto ms = [](const MeanStd& m) {
        return m.n == 0 ? std::string("–") : fixed3(m.mean) + " ± " + fixed3(m.std);
      };
      md += fmt::format("| {} | {} | {} | {} |", r.label, kept, ms(r.det), ms(r.sample));
      if (align) {
        const auto it = std::find_if(al.begin(), al.end(),
                                     [&](const LabelAlignment& a) { return a.label == r.label; });
        if (it == al.end())
          md += " – | – | 0 |";
        else
          md += fmt::format(" {} | {} | {} |", ms(it->all), ms(it->near), it->n_near);
      }
      md += "\n";
    }
    md += fmt::format(
        "\nPer behaviour checkpoint label (SAC env steps of the task's behaviour agent): its "
        "evaluation return (collect.csv, deterministic and stochastic policy), mean ± sample std "
        "over the tasks; kept: the labels whose rollouts the training (`data.train_epoch`) and "
        "test (`data.eval_epoch`) tasks' datasets keep.{}\n",
        align ? fmt::format(
                    " cos(a, goal − s): the cosine between the dataset's action and the direction "
                    "to the task's goal, the mean over the task's transitions of that label, then "
                    "mean ± std over the tasks (1: every action points at the goal; about 0: "
                    "random); near the start (|s| < {}) the position says nothing about the goal, "
                    "so aligned actions there identify the task from (s, a) alone.",
                    kNearRadius)
              : std::string());
    if (c->planar && !c->alignment_note.empty())
      md += fmt::format("\nGoal alignment: {}.\n", c->alignment_note);
    const std::string stem =
        file_safe(env) + "_data" + (shown == 0 ? std::string() : fmt::format("_{}", shown + 1));
    ++shown;
    add_figure(md, data_figure(*c, stem), figures, figure_no);
  }
}

void env_section(std::string& md, std::string& meter_csv, const std::string& env,
                 const std::vector<const Group*>& groups,
                 const std::vector<const Collection*>& collections, const Meters& meters,
                 std::vector<Figure>& figures, std::vector<std::string>& notes, int& figure_no) {
  md += fmt::format("\n## {}\n", env);
  data_section(md, env, collections, figures, notes, figure_no);
  md += "\n### Final test return\n\n";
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

  meter_section(md, meter_csv, groups, meters);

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

  // where that time went: the profiling counters of profile.json (report/profile_table.hpp)
  ProfileSection profiled = profile_section(env, groups);
  md += profiled.markdown;
  if (profiled.figure) add_figure(md, std::move(*profiled.figure), figures, figure_no);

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
  for (Figure& f : mine) add_figure(md, std::move(f), figures, figure_no);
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

ReportFiles build_report(const std::vector<Run>& runs, const std::vector<Collection>& collections,
                         const std::vector<std::filesystem::path>& unfinished) {
  const std::vector<Group> groups = group_runs(runs);
  Meters meters;
  for (const Run& r : runs) meters.emplace_back(&r, measure_run(r));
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
      "trajectories.jsonl | latents.jsonl |\n";
  md += "|---|---|---|---:|---|---:|---|---|\n";
  for (const Group& g : groups)
    for (const Run* r : g.runs)
      md += fmt::format("| `{}` | {} | {} | {} | `{}` | {} | {} | {} |\n", cell(r->dir.string()),
                        cell(g.env), cell(g.label), r->results.seed, cell(r->results.config_hash),
                        r->results.iteration, r->has_traces ? "yes" : "no",
                        r->has_probe ? "yes" : "no");
  if (!unfinished.empty()) {
    md += fmt::format(
        "\nLeft out, not finished (no results.json yet: a run still going, or a collection):");
    for (const std::filesystem::path& d : unfinished) md += fmt::format(" `{}`", cell(d.string()));
    md += "\n";
    out.notes.push_back(
        fmt::format("{} director{} without results.json left out (listed in "
                    "report.md)",
                    unfinished.size(), unfinished.size() == 1 ? "y" : "ies"));
  }
  std::string meter_csv = "env,group,algo,seed,protocol,measure,value\n";
  int figure_no = 0;
  for (const auto& [env, gs] : by_env(groups)) {
    std::vector<const Collection*> mine;
    for (const Collection& c : collections)
      if (c.env == env) mine.push_back(&c);
    env_section(md, meter_csv, env, gs, mine, meters, out.figures, out.notes, figure_no);
  }
  out.files.emplace_back("meter.csv", std::move(meter_csv));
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
    for (const auto& [name, bytes] : files.files) {
      names.push_back(name);
      write_file_atomic(out_stage.path() / name, bytes);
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
