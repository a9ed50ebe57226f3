#include "engine/report/data_diag.hpp"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <fstream>
#include <iterator>
#include <limits>
#include <map>
#include <system_error>

#include <fmt/format.h>

#include "engine/collect/paths.hpp"
#include "engine/core/csv.hpp"
#include "engine/core/error.hpp"
#include "engine/data/dataset.hpp"
#include "engine/report/gnuplot.hpp"
#include "envs/robots.hpp"

namespace csro::report {
namespace {

namespace fs = std::filesystem;
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

[[noreturn]] void bad_cell(const std::string& file, int line, std::string_view column,
                           std::string expected, std::string_view found) {
  throw Error(
      {.file = file,
       .line = line,
       .key = std::string(column),
       .expected = std::move(expected),
       .found = found.empty() ? std::string("an empty cell") : "'" + std::string(found) + "'"});
}

template <class T>
T cell_number(const CsvRow& row, std::size_t col, std::string_view column, const char* expected,
              const std::string& file) {
  const std::string& s = row.fields[col];
  T v{};
  const auto [p, ec] = std::from_chars(s.data(), s.data() + s.size(), v);
  if (ec != std::errc() || p != s.data() + s.size()) bad_cell(file, row.line, column, expected, s);
  return v;
}

std::string read_file(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  if (in.bad())
    throw Error({.file = p.string(), .message = "cannot read the file", .exit_code = 1});
  return text;
}

// where a run's collection may be (see data_diag.hpp), in order, without repeats
std::vector<fs::path> candidates(const Run& run) {
  const std::string& dir = run.config->data.dir;
  if (dir.empty()) return {run.dir};
  const fs::path d(dir);
  std::vector<fs::path> out = {d};
  if (d.is_relative()) {
    const fs::path parent = run.dir.parent_path();
    out.push_back(parent / d);
    if (d.has_filename())
      out.push_back(parent / d.filename());
    else if (d.parent_path().has_filename())
      out.push_back(parent / d.parent_path().filename());
  }
  std::vector<fs::path> unique;
  for (const fs::path& p : out)
    if (std::find(unique.begin(), unique.end(), p.lexically_normal()) == unique.end())
      unique.push_back(p.lexically_normal());
  return unique;
}

void load_alignment(Collection& c, const config::Config& cfg) {
  config::Config where = cfg;
  where.data.dir = c.dir.string();
  int missing = 0;
  for (int task = 0; task < cfg.env.n_tasks; ++task) {
    const fs::path path = collect::dataset_path(where, c.dir, task);
    std::error_code ec;
    if (!fs::is_regular_file(path, ec)) {
      ++missing;
      continue;
    }
    const DatasetInfo info = read_dataset_info(path);
    DatasetExpect expect;
    expect.obs_dim = info.obs_dim;
    expect.act_dim = info.act_dim;
    expect.env_name = c.env;
    const TaskBuffer buf = load_dataset(path, expect);
    if (buf.task_params().size() < 2 || info.obs_dim < 2 || info.act_dim < 2) {
      c.alignment_note = fmt::format(
          "{}: the task parameters, observations and actions are not points in the plane "
          "(task_params of {} numbers, obs_dim {}, act_dim {})",
          path.string(), buf.task_params().size(), info.obs_dim, info.act_dim);
      c.alignment.clear();
      return;
    }
    for (TaskAlignment& a :
         goal_alignment(task, buf.arrays(), info.obs_dim, info.act_dim, buf.task_params()))
      c.alignment.push_back(a);
  }
  if (missing == cfg.env.n_tasks)
    c.alignment_note = fmt::format("no dataset in {}", (c.dir / "datasets").string());
  else if (missing > 0)
    c.alignment_note = fmt::format("{} of the {} tasks' datasets are not in {}", missing,
                                   cfg.env.n_tasks, (c.dir / "datasets").string());
}

MeanStd finite_mean_std(const std::vector<double>& v) {
  std::vector<double> finite;
  for (double x : v)
    if (std::isfinite(x)) finite.push_back(x);
  return mean_std(finite);
}

std::string band_block(const std::vector<std::pair<std::int64_t, MeanStd>>& pts, Range& x,
                       Range& y) {
  std::string rows = "# label mean std mean-std mean+std n_tasks\n";
  for (const auto& [label, m] : pts) {
    if (m.n == 0) continue;
    rows += fmt::format("{} {} {} {} {} {}\n", label, num(m.mean), num(m.std), num(m.mean - m.std),
                        num(m.mean + m.std), m.n);
    x.add(static_cast<double>(label));
    y.add(m.mean - m.std);
    y.add(m.mean + m.std);
  }
  return rows;
}

}  // namespace

std::vector<BehaviourReturn> parse_collect_csv(std::string_view text, const std::string& file) {
  const CsvTable t = parse_csv(text, file);
  static constexpr std::string_view kCols[] = {"task", "label", "step", "det_return",
                                               "sample_return_mean"};
  std::size_t col[5];
  for (int i = 0; i < 5; ++i) {
    col[i] = t.column(kCols[i]);
    if (col[i] == CsvTable::npos)
      throw Error({.file = file,
                   .line = t.header_line,
                   .key = std::string(kCols[i]),
                   .expected = "a header task,label,step,det_return,sample_return_mean",
                   .found = t.header.empty() ? std::string("an empty file")
                                             : "'" + join_csv_fields(t.header) + "'"});
  }
  std::vector<BehaviourReturn> out;
  for (const CsvRow& r : t.rows) {
    BehaviourReturn b;
    b.task = cell_number<int>(r, col[0], kCols[0], "a task index", file);
    b.label = cell_number<std::int64_t>(r, col[1], kCols[1], "an integer label", file);
    b.step = cell_number<std::int64_t>(r, col[2], kCols[2], "an integer step", file);
    b.det_return = cell_number<double>(r, col[3], kCols[3], "a number or nan", file);
    b.sample_return = cell_number<double>(r, col[4], kCols[4], "a number or nan", file);
    if (b.task < 0) bad_cell(file, r.line, kCols[0], "a task index >= 0", r.fields[col[0]]);
    if (std::isinf(b.det_return))
      bad_cell(file, r.line, kCols[3], "a number or nan", r.fields[col[3]]);
    if (std::isinf(b.sample_return))
      bad_cell(file, r.line, kCols[4], "a number or nan", r.fields[col[4]]);
    out.push_back(b);
  }
  return out;
}

std::vector<TaskAlignment> goal_alignment(int task, const TransitionArrays& data, int obs_dim,
                                          int act_dim, std::span<const float> goal,
                                          double near_radius) {
  struct Sum {
    double all = 0, near = 0;
    std::int64_t n_all = 0, n_near = 0;
  };
  std::map<std::int64_t, Sum> by_label;
  const std::size_t n = data.behavior_step.size();
  const auto s_dim = static_cast<std::size_t>(obs_dim), a_dim = static_cast<std::size_t>(act_dim);
  for (std::size_t i = 0; i < n; ++i) {
    const double sx = data.observations[i * s_dim], sy = data.observations[i * s_dim + 1];
    const double ax = data.actions[i * a_dim], ay = data.actions[i * a_dim + 1];
    const double dx = goal[0] - sx, dy = goal[1] - sy;
    const double na = std::hypot(ax, ay), nd = std::hypot(dx, dy);
    if (!(na > 0) || !(nd > 0)) continue;
    const double cos = (ax * dx + ay * dy) / (na * nd);
    Sum& s = by_label[data.behavior_step[i]];
    s.all += cos;
    ++s.n_all;
    if (std::hypot(sx, sy) < near_radius) {
      s.near += cos;
      ++s.n_near;
    }
  }
  std::vector<TaskAlignment> out;
  for (const auto& [label, s] : by_label)
    out.push_back({task, label, s.all / static_cast<double>(s.n_all),
                   s.n_near > 0 ? s.near / static_cast<double>(s.n_near) : kNaN, s.n_all,
                   s.n_near});
  return out;
}

std::vector<std::int64_t> kept_labels(std::span<const std::int64_t> range) {
  std::vector<std::int64_t> out;
  if (range.size() == 3 && range[2] > 0)
    for (std::int64_t l = range[0]; l < range[1]; l += range[2]) out.push_back(l);
  return out;
}

std::vector<Collection> load_collections(const std::vector<Run>& runs) {
  std::vector<Collection> out;
  std::vector<fs::path> keys;  // per collection: its canonical directory (or data.dir)
  for (const Run& run : runs) {
    if (!run.config) continue;
    const config::Config& cfg = *run.config;
    fs::path found;
    const std::vector<fs::path> tried = candidates(run);
    for (const fs::path& p : tried) {
      std::error_code ec;
      if (fs::is_regular_file(p / "collect.csv", ec)) {
        found = p;
        break;
      }
    }
    std::error_code ec;
    // not found: the same data.dir is one collection, data.dir = "" each run's own
    const fs::path key = !found.empty()
                             ? fs::weakly_canonical(found, ec)
                             : fs::path(run.results.env + ":" +
                                        (cfg.data.dir.empty() ? run.dir.string() : cfg.data.dir));
    const auto it = std::find(keys.begin(), keys.end(), key);
    if (it != keys.end()) {
      out[static_cast<std::size_t>(it - keys.begin())].runs.push_back(run.dir);
      continue;
    }
    keys.push_back(key);
    Collection c;
    c.env = run.results.env;
    c.data_dir = cfg.data.dir;
    c.runs.push_back(run.dir);
    c.train_labels = kept_labels(cfg.data.train_epoch);
    c.eval_labels = kept_labels(cfg.data.eval_epoch);
    const envs::RobotInfo* robot = envs::find_robot(c.env);
    c.planar = robot != nullptr && robot->context_figure;
    if (found.empty()) {
      c.dir = cfg.data.dir.empty() ? run.dir : fs::path(cfg.data.dir);
      c.tried = tried;
    } else {
      c.dir = found;
      c.found = true;
      const fs::path csv = found / "collect.csv";
      c.returns = parse_collect_csv(read_file(csv), csv.string());
      if (c.planar) load_alignment(c, cfg);
    }
    out.push_back(std::move(c));
  }
  return out;
}

std::vector<LabelReturn> label_returns(const std::vector<BehaviourReturn>& rows) {
  std::map<std::int64_t, std::pair<std::vector<double>, std::vector<double>>> by;
  for (const BehaviourReturn& r : rows) {
    by[r.label].first.push_back(r.det_return);
    by[r.label].second.push_back(r.sample_return);
  }
  std::vector<LabelReturn> out;
  for (const auto& [label, v] : by)
    out.push_back({label, finite_mean_std(v.first), finite_mean_std(v.second)});
  return out;
}

std::vector<LabelAlignment> label_alignment(const std::vector<TaskAlignment>& rows) {
  struct Acc {
    std::vector<double> all, near;
    std::int64_t n_all = 0, n_near = 0;
  };
  std::map<std::int64_t, Acc> by;
  for (const TaskAlignment& r : rows) {
    Acc& a = by[r.label];
    a.all.push_back(r.cos_all);
    a.near.push_back(r.cos_near);
    a.n_all += r.n_all;
    a.n_near += r.n_near;
  }
  std::vector<LabelAlignment> out;
  for (const auto& [label, a] : by)
    out.push_back({label, finite_mean_std(a.all), finite_mean_std(a.near), a.n_all, a.n_near});
  return out;
}

Figure data_figure(const Collection& c, const std::string& stem) {
  Figure f;
  f.stem = stem;
  const std::string dat = stem + ".dat";
  Blocks data;
  Range x, y;
  std::vector<std::pair<std::int64_t, MeanStd>> det, sample;
  for (const LabelReturn& r : label_returns(c.returns)) {
    det.emplace_back(r.label, r.det);
    sample.emplace_back(r.label, r.sample);
  }
  const int det_i =
      data.add(c.env + ": deterministic return per label, over tasks", band_block(det, x, y));
  const int sample_i = data.add(c.env + ": stochastic (sampled) return per label, over tasks",
                                band_block(sample, x, y));
  bool have_sample = false;
  for (const auto& [l, m] : sample) have_sample = have_sample || m.n > 0;
  // the kept labels, drawn at the bottom of the panel
  std::string kept_rows = "# label\n";
  for (std::int64_t l : c.train_labels) {
    kept_rows += fmt::format("{}\n", l);
    x.add(static_cast<double>(l));
  }
  const int kept_i = data.add("labels data.train_epoch keeps", kept_rows);
  const Range xr = x.padded(0.03), yr = y.padded(0.08);

  const bool align = c.planar && !c.alignment.empty();
  int cos_all_i = -1, cos_near_i = -1;
  if (align) {
    std::vector<std::pair<std::int64_t, MeanStd>> all, near;
    for (const LabelAlignment& a : label_alignment(c.alignment)) {
      all.emplace_back(a.label, a.all);
      near.emplace_back(a.label, a.near);
    }
    Range ax, ay;
    cos_all_i = data.add("cos(a, goal - s) per label, mean over tasks of each task's mean",
                         band_block(all, ax, ay));
    cos_near_i =
        data.add(fmt::format("the same for |s| < {}", kNearRadius), band_block(near, ax, ay));
  }
  f.data = std::move(data.text);

  const int panels = align ? 2 : 1;
  std::string s = header(stem, c.env + ": the behaviour data per checkpoint label",
                         panels == 2 ? 1300 : 760, 470);
  s += fmt::format("set multiplot layout 1,{} title {}\n", panels,
                   gp_quoted(fmt::format("{}: behaviour data per checkpoint label ({})", c.env,
                                         c.dir.string())));
  s += "set style fill transparent solid 0.18 noborder\nset grid\nset key below horizontal height "
       "1\n";
  s += fmt::format("set xrange {}\n", xr.gp());
  s += "set xlabel \"behaviour checkpoint label (SAC env steps)\"\n";
  if (!c.train_labels.empty())
    s += fmt::format(
        "set object 1 rect from {},graph 0 to {},graph 1 behind fc rgb \"#eeeeee\" fs solid 1.0 "
        "noborder\n",
        c.train_labels.front(), c.train_labels.back());
  s += fmt::format("set yrange {}\nset ylabel \"behaviour return (mean ± std over tasks)\"\n",
                   yr.gp());
  s += "set title \"return per label (shaded: the labels data.train_epoch keeps)\"\n";
  std::vector<std::string> el;
  el.push_back(fmt::format("'{}' index {} using 1:4:5 with filledcurves lc rgb \"#1f77b4\" notitle",
                           dat, det_i));
  el.push_back(fmt::format(
      "'{}' index {} using 1:2 with linespoints pt 7 ps 0.6 lw 2 lc rgb \"#1f77b4\" title "
      "\"deterministic policy\"",
      dat, det_i));
  if (have_sample) {
    el.push_back(fmt::format(
        "'{}' index {} using 1:4:5 with filledcurves lc rgb \"#ff7f0e\" notitle", dat, sample_i));
    el.push_back(fmt::format(
        "'{}' index {} using 1:2 with linespoints pt 6 ps 0.7 lw 1.5 lc rgb \"#ff7f0e\" title "
        "\"stochastic policy (what the dataset holds)\"",
        dat, sample_i));
  }
  if (!c.train_labels.empty())
    el.push_back(fmt::format(
        "'{}' index {} using 1:({:.9g}) with points pt 9 ps 1.2 lc rgb \"#2ca02c\" title \"kept "
        "label\"",
        dat, kept_i, yr.lo + 0.03 * (yr.hi - yr.lo)));
  s += plot(el);
  if (align) {
    s += "unset object 1\n";
    s += "set yrange [-1.05:1.05]\nset ylabel \"cos(a, goal - s) (mean ± std over tasks)\"\n";
    s += "set title \"how the dataset's actions point at the goal\"\n";
    s += plot({fmt::format("'{}' index {} using 1:4:5 with filledcurves lc rgb \"#9467bd\" notitle",
                           dat, cos_all_i),
               fmt::format("'{}' index {} using 1:2 with linespoints pt 7 ps 0.6 lw 2 lc rgb "
                           "\"#9467bd\" title \"every transition\"",
                           dat, cos_all_i),
               fmt::format("'{}' index {} using 1:4:5 with filledcurves lc rgb \"#d62728\" notitle",
                           dat, cos_near_i),
               fmt::format("'{}' index {} using 1:2 with linespoints pt 6 ps 0.7 lw 1.5 lc rgb "
                           "\"#d62728\" title \"|s| < {}\"",
                           dat, cos_near_i, kNearRadius)});
  }
  s += "unset multiplot\n";
  f.script = std::move(s);
  f.caption = fmt::format(
      "The data of {} (collection `{}`): the behaviour agents' evaluation return at each "
      "checkpoint label (collect.csv: `det_return`, the deterministic policy, blue; "
      "`sample_return_mean`, the stochastic policy whose rollouts the datasets hold, orange), mean "
      "± sample std over the {} tasks; the shaded span and the green triangles are the labels "
      "`data.train_epoch` keeps for meta-training.{}",
      c.env, c.dir.string(),
      [&] {
        std::vector<int> tasks;
        for (const BehaviourReturn& r : c.returns)
          if (std::find(tasks.begin(), tasks.end(), r.task) == tasks.end()) tasks.push_back(r.task);
        return tasks.size();
      }(),
      align ? fmt::format(" Right: per label, the cosine between the dataset's action a and the "
                          "direction to the goal, goal − s (1: straight at the goal; about 0: "
                          "random actions), averaged over each task's transitions of that label, "
                          "then mean ± std over tasks; red: only transitions with |s| < {}, near "
                          "the start, where the position says nothing about the goal yet: actions "
                          "aligned there tell the task from (s, a) alone.",
                          kNearRadius)
            : std::string());
  return f;
}

}  // namespace csro::report
