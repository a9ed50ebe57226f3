#include "engine/report/plots.hpp"

#include <algorithm>
#include <array>
#include <cctype>
#include <cmath>
#include <limits>
#include <numbers>
#include <string_view>

#include <fmt/format.h>

#include "engine/report/gnuplot.hpp"
#include "engine/report/pca.hpp"
#include "envs/robots.hpp"

namespace csro::report {
namespace {

constexpr const char* kNpOnlineColour = "#1f77b4";
constexpr const char* kOfflineColour = "#ff7f0e";

std::string band_rows(const Band& b, Range& x, Range& y) {
  std::string rows = "# steps mean std mean-std mean+std\n";
  for (std::size_t i = 0; i < b.steps.size(); ++i) {
    const double lo = b.mean[i] - b.std[i], hi = b.mean[i] + b.std[i];
    rows += fmt::format("{} {} {} {} {}\n", b.steps[i], num(b.mean[i]), num(b.std[i]), num(lo),
                        num(hi));
    x.add(static_cast<double>(b.steps[i]));
    y.add(lo);
    y.add(hi);
  }
  return rows;
}

// a band and its mean line from one data block
// `line`: the line's style, e.g. "lw 2" ("lw 1.5 dt 2" to stay visible on top of another)
void band_elements(std::vector<std::string>& out, const std::string& dat, int index,
                   const char* rgb, const std::string& title, const char* line = "lw 2") {
  out.push_back(fmt::format("'{}' index {} using 1:4:5 with filledcurves lc rgb \"{}\" notitle",
                            dat, index, rgb));
  out.push_back(
      fmt::format("'{}' index {} using 1:2 with linespoints pt 7 ps 0.6 {} lc rgb \"{}\" title {}",
                  dat, index, line, rgb, gp_quoted(title)));
}

std::string seeds(int n) {
  return fmt::format("n={} seed{}", n, n == 1 ? "" : "s");
}

const Run* first_with_traces(const Group& g) {
  for (const Run* r : g.runs)
    if (r->has_traces) return r;
  return nullptr;
}

}  // namespace

std::string file_safe(const std::string& name) {
  std::string out = name;
  for (char& c : out)
    if (!(std::isalnum(static_cast<unsigned char>(c)) || c == '_' || c == '-')) c = '_';
  return out.empty() ? std::string("_") : out;
}

Figure curves_figure(const std::string& env, const std::vector<const Group*>& groups) {
  Figure f;
  f.stem = file_safe(env) + "_curves";
  const std::string dat = f.stem + ".dat";
  Blocks data;
  Range x, y;
  std::vector<std::array<int, kNumProtocols>> index(groups.size());
  for (std::size_t a = 0; a < groups.size(); ++a)
    for (int p = 0; p < kNumProtocols; ++p) {
      const Band b = curve_band(*groups[a], p);
      index[a][static_cast<std::size_t>(p)] =
          data.add(fmt::format("{} / {} / {} ({})", env, groups[a]->label,
                               kProtocolNames[static_cast<std::size_t>(p)],
                               seeds(static_cast<int>(groups[a]->runs.size()))),
                   band_rows(b, x, y));
    }
  f.data = std::move(data.text);
  std::string s = header(f.stem, env + ": learning curves per meta-test protocol", 1500, 470);
  s += fmt::format(
      "set multiplot layout 1,3 title {}\n",
      gp_quoted(
          env +
          ": test return vs training steps (line: mean over seeds, band: mean ± 1 sample std)"));
  s += "set style fill transparent solid 0.18 noborder\nset grid\nset key below horizontal height "
       "1\n";
  s += fmt::format("set xrange {}\nset yrange {}\n", x.padded(0.02).gp(), y.padded(0.06).gp());
  s += "set xlabel \"training steps\"\nset ylabel \"test return (mean over test tasks)\"\n";
  for (int p = 0; p < kNumProtocols; ++p) {
    s += fmt::format(
        "set title {}\n",
        gp_quoted(std::string(kProtocolNames[static_cast<std::size_t>(p)]) + " protocol"));
    std::vector<std::string> el;
    for (std::size_t a = 0; a < groups.size(); ++a)
      band_elements(el, dat, index[a][static_cast<std::size_t>(p)], colour(a),
                    fmt::format("{} ({})", groups[a]->label,
                                seeds(static_cast<int>(groups[a]->runs.size()))));
    s += plot(el);
  }
  s += "unset multiplot\n";
  f.script = std::move(s);
  f.caption = fmt::format(
      "Learning curves on {}: test return (mean over the test tasks of each evaluation run's "
      "last-episode "
      "return, as progress.csv logs it) against training steps, one panel per meta-test protocol: "
      "np_online "
      "(CSRO's non-prior online context: uniform-action steps, then the policy), offline (context "
      "from the test "
      "task's offline dataset), prior (online context starting from z = 0). One line per "
      "algorithm: mean over "
      "seeds at the training steps every seed evaluated; band: ± 1 sample standard deviation over "
      "seeds "
      "(none with one seed). All panels share the y axis.",
      env);
  return f;
}

Figure shift_figure(const std::string& env, const std::vector<const Group*>& groups) {
  Figure f;
  f.stem = file_safe(env) + "_shift";
  const std::string dat = f.stem + ".dat";
  Blocks data;
  Range x, y;
  std::vector<std::array<int, 2>> index(groups.size());
  for (std::size_t a = 0; a < groups.size(); ++a) {
    const int protos[2] = {kOffline, kNpOnline};
    for (int i = 0; i < 2; ++i)
      index[a][static_cast<std::size_t>(i)] =
          data.add(fmt::format("{} / {} / {}", env, groups[a]->label,
                               kProtocolNames[static_cast<std::size_t>(protos[i])]),
                   band_rows(curve_band(*groups[a], protos[i]), x, y));
  }
  f.data = std::move(data.text);
  const int cols = static_cast<int>(groups.size());
  std::string s = header(f.stem, env + ": offline vs np_online test return per algo",
                         std::max(700, 540 * cols), 470);
  s += fmt::format(
      "set multiplot layout 1,{} title {}\n", cols,
      gp_quoted(
          env +
          ": context shift, offline vs np_online test return (mean ± 1 sample std over seeds)"));
  s += "set style fill transparent solid 0.18 noborder\nset grid\nset key below horizontal height "
       "1\n";
  s += fmt::format("set xrange {}\nset yrange {}\n", x.padded(0.02).gp(), y.padded(0.06).gp());
  s += "set xlabel \"training steps\"\nset ylabel \"test return (mean over test tasks)\"\n";
  for (std::size_t a = 0; a < groups.size(); ++a) {
    s += fmt::format("set title {}\n",
                     gp_quoted(fmt::format("{} ({})", groups[a]->label,
                                           seeds(static_cast<int>(groups[a]->runs.size())))));
    std::vector<std::string> el;
    // thick offline under a thin dashed np_online: both stay visible where they coincide
    band_elements(el, dat, index[a][0], kOfflineColour, "offline context", "lw 4");
    band_elements(el, dat, index[a][1], kNpOnlineColour, "np_online context", "lw 1.5 dt 2");
    s += plot(el);
  }
  s += "unset multiplot\n";
  f.script = std::move(s);
  f.caption = fmt::format(
      "Context shift on {}: per algorithm, the test return with offline context (orange, context "
      "from the "
      "test task's offline dataset, i.e. the data distribution the encoder was trained on) against "
      "np_online "
      "(blue, context the agent collects itself) over training; mean over seeds with a ± 1 sample "
      "std band. "
      "The vertical distance between the curves is the context-shift gap of the table above.",
      env);
  return f;
}

Figure context_figure(const std::vector<const Group*>& groups) {
  Figure f;
  f.stem = "point_robot_context";
  const std::string dat = f.stem + ".dat";
  struct Panel {
    const Group* g;
    const Run* run;
    const TaskTrace* trace;
  };
  std::vector<Panel> panels;
  int cols = 0;
  std::string picked, missing;
  for (const Group* g : groups) {
    const Run* r = first_with_traces(*g);
    if (r == nullptr) {
      missing += (missing.empty() ? "" : ", ") + g->label;
      continue;
    }
    const std::size_t n = r->traces.size();
    std::vector<std::size_t> which = {0};
    if (n > 1) which.push_back(n / 2);
    cols = std::max(cols, static_cast<int>(which.size()));
    std::string tasks;
    for (std::size_t i : which) {
      panels.push_back({g, r, &r->traces[i]});
      tasks += fmt::format("{}task {}", tasks.empty() ? "" : " and ", r->traces[i].task);
    }
    picked += fmt::format("{}{} seed {}: {}", picked.empty() ? "" : "; ", g->label, r->results.seed,
                          tasks);
  }
  if (panels.empty()) return Figure{};
  const int rows = static_cast<int>(panels.size() + static_cast<std::size_t>(cols) - 1) / cols;

  Blocks data;
  Range x, y;
  x.add(-1);
  x.add(1);
  y.add(0);
  y.add(1);
  std::string circle = "# x y\n";
  for (int i = 0; i <= 180; ++i) {
    const double t = std::numbers::pi * i / 180.0;
    circle += fmt::format("{} {}\n", num(std::cos(t)), num(std::sin(t)));
  }
  const int circle_index = data.add("the goal semicircle: unit radius, angles 0 to pi", circle);
  auto points = [&](const std::vector<std::vector<double>>& obs) {
    std::string out = "# x y\n";
    for (const auto& o : obs)
      if (o.size() >= 2) {
        out += fmt::format("{} {}\n", num(o[0]), num(o[1]));
        x.add(o[0]);
        y.add(o[1]);
      }
    return out;
  };
  // the legend is drawn once, below the panels, by a plot of its own that only has a key
  struct Kind {
    const char* name;
    const char* style;
    bool used = false;
  };
  Kind kinds[5] = {
      {"goal semicircle", "with lines lw 1 lc rgb \"#aaaaaa\""},
      {"random-action context", "with points pt 7 ps 0.55 lc rgb \"#2ca02c\""},
      {"policy context", "with points pt 6 ps 0.7 lc rgb \"#ff7f0e\""},
      {"evaluation episode", "with linespoints pt 7 ps 0.45 lw 1.5 lc rgb \"#1f77b4\""},
      {"goal", "with points pt 3 ps 3 lw 2 lc rgb \"#d62728\""}};
  auto element = [&](int kind, int index) {
    kinds[kind].used = true;
    return fmt::format("'{}' index {} using 1:2 {} notitle", dat, index, kinds[kind].style);
  };
  std::vector<std::pair<std::string, std::vector<std::string>>>
      plotted;  // (panel title, plot elements)
  for (const Panel& p : panels) {
    const TaskTrace& t = *p.trace;
    const std::string what =
        fmt::format("{} seed {} task {}", p.g->label, p.run->results.seed, t.task);
    std::vector<std::string> el;
    el.push_back(element(0, circle_index));
    if (!t.random_context.empty())
      el.push_back(element(1, data.add(what + ": random_context", points(t.random_context))));
    if (!t.policy_context.empty())
      el.push_back(element(2, data.add(what + ": policy_context", points(t.policy_context))));
    if (!t.trajectory.empty())
      el.push_back(element(
          3, data.add(what + ": trajectory (reset observation first)", points(t.trajectory))));
    std::string goal;
    if (t.params.size() >= 2) {
      el.push_back(element(4, data.add(what + ": goal", points({t.params}))));
      goal = fmt::format(", goal ({:.2f}, {:.2f})", t.params[0], t.params[1]);
    }
    plotted.emplace_back(fmt::format("{} seed {}: task {}{}, return {:.2f}", p.g->label,
                                     p.run->results.seed, t.task, goal, t.ret),
                         std::move(el));
  }
  f.data = std::move(data.text);

  // panels sized to the data's aspect ratio (equal axis scales), placed by hand
  const Range xr = x.padded(0.05), yr = y.padded(0.05);
  const double aspect = (yr.hi - yr.lo) / (xr.hi - xr.lo);
  const int plot_w = 440, panel_w = plot_w + 110, title_h = 40, legend_h = cols > 1 ? 40 : 75;
  const int panel_h = static_cast<int>(std::lround(plot_w * std::min(aspect, 2.0))) + 110;
  const int width = panel_w * cols, height = title_h + panel_h * rows + legend_h;
  std::string s =
      header(f.stem, "point_robot: context and evaluation trajectory per test task", width, height);
  s += fmt::format("set multiplot title {}\n",
                   gp_quoted("point_robot: what the agent saw (context) and did (evaluation "
                             "episode), final evaluation"));
  s += "set size ratio -1\nset grid\n";
  s += fmt::format("set xrange {}\nset yrange {}\n", xr.gp(), yr.gp());
  s += "set xlabel \"x\"\nset ylabel \"y\"\n";
  for (std::size_t i = 0; i < plotted.size(); ++i) {
    const int r = static_cast<int>(i) / cols, c = static_cast<int>(i) % cols;
    s += fmt::format("set origin {:.4f},{:.4f}\nset size {:.4f},{:.4f}\n",
                     static_cast<double>(c) / cols,
                     static_cast<double>(legend_h + (rows - 1 - r) * panel_h) / height, 1.0 / cols,
                     static_cast<double>(panel_h) / height);
    s += fmt::format("set title {}\n", gp_quoted(plotted[i].first));
    s += plot(plotted[i].second);
  }
  s += fmt::format(
      "# the legend\nset origin 0,0\nset size 1,{:.4f}\nset size noratio\nunset title\nunset "
      "xlabel\nunset ylabel\n"
      "unset border\nunset tics\nunset grid\nset lmargin 0\nset rmargin 0\nset tmargin 0\nset "
      "bmargin 0\n"
      "set xrange [0:1]\nset yrange [0:1]\nset key center center horizontal maxrows {} font \",9\" "
      "samplen 3\n",
      static_cast<double>(legend_h) / height, cols > 1 ? 1 : 3);
  std::vector<std::string> legend;
  for (const Kind& k : kinds)
    if (k.used) legend.push_back(fmt::format("NaN {} title {}", k.style, gp_quoted(k.name)));
  s += plot(legend);
  s += "unset multiplot\n";
  f.script = std::move(s);
  f.caption = fmt::format(
      "Point robot, final evaluation (np_online protocol, run 0, from trajectories.jsonl) for the "
      "first and the "
      "middle test task of the lowest seed of each algorithm ({}). Per panel: the goal (red star), "
      "the semicircle "
      "of possible goals (thin grey line), the positions reached by the context transitions taken "
      "with uniform "
      "random actions (green dots) and with the policy (orange circles), and the last scored "
      "evaluation episode "
      "(blue line with points, from the reset position). Both axes have the same scale.{}",
      picked,
      missing.empty()
          ? ""
          : fmt::format(
                " Not shown, no trajectories.jsonl (runs older than the context traces): {}.",
                missing));
  return f;
}

double task_colour(const std::string& env, int task, const std::vector<double>& params) {
  if (params.empty()) return task;
  // a run of an env this build does not know, or too few parameters: the first parameter
  const envs::RobotInfo* robot = envs::find_robot(env);
  const bool own = robot != nullptr && params.size() >= robot->task_scalar.reads;
  return (own ? robot->task_scalar : envs::kFirstTaskParam).of(params);
}

std::string task_colour_label(const std::string& env, bool have_params) {
  if (!have_params) return "test task index";
  const envs::RobotInfo* robot = envs::find_robot(env);
  return std::string((robot != nullptr ? robot->task_scalar : envs::kFirstTaskParam).label);
}

Figure latent_figure(const std::string& env, const std::vector<const Group*>& groups) {
  Figure f;
  f.stem = file_safe(env) + "_z_pca";
  const std::string dat = f.stem + ".dat";
  Blocks data;
  Range colours;
  bool have_params = true;
  struct Column {
    const Group* g;
    const Run* run;
    Pca2 pca;
    Range x, y;
    int index[2];
  };
  std::vector<Column> columns;
  for (const Group* g : groups) {
    const Run* r = g->runs.front();
    for (const TaskLatent& t : r->latents.tasks) {
      const auto it = std::find_if(r->results.per_task.begin(), r->results.per_task.end(),
                                   [&](const TaskResult& tr) { return tr.task == t.task; });
      if (it == r->results.per_task.end() || it->params.empty()) have_params = false;
    }
  }
  for (const Group* g : groups) {
    Column c{g, g->runs.front(), {}, {}, {}, {0, 0}};
    const Latents& lat = c.run->latents;
    std::vector<std::vector<double>> zs;
    for (const TaskLatent& t : lat.tasks) zs.push_back(t.z_np_online);
    for (const TaskLatent& t : lat.tasks) zs.push_back(t.z_offline);
    c.pca = pca_2d(zs);  // one projection for both rows, so they share axes
    for (int row = 0; row < 2; ++row) {
      std::string rows = "# pc1 pc2 colour task\n";
      for (std::size_t i = 0; i < lat.tasks.size(); ++i) {
        const auto& pt = c.pca.projected[static_cast<std::size_t>(row) * lat.tasks.size() + i];
        std::vector<double> params;
        for (const TaskResult& tr : c.run->results.per_task)
          if (tr.task == lat.tasks[i].task) params = tr.params;
        const double col =
            task_colour(env, lat.tasks[i].task, have_params ? params : std::vector<double>{});
        rows += fmt::format("{} {} {} {}\n", num(pt[0]), num(pt[1]), num(col), lat.tasks[i].task);
        c.x.add(pt[0]);
        c.y.add(pt[1]);
        colours.add(col);
      }
      c.index[row] = data.add(
          fmt::format("{} / {} seed {} / {} z at iteration {}, PCA of both rows", env, g->label,
                      c.run->results.seed, row == 0 ? "np_online" : "offline", lat.iteration),
          rows);
    }
    columns.push_back(std::move(c));
  }
  f.data = std::move(data.text);
  const int cols = static_cast<int>(columns.size());
  Range cb = colours;
  if (!(cb.hi > cb.lo)) cb = cb.padded(0.0);
  std::string s =
      header(f.stem, env + ": PCA of the task latents z", std::max(640, 600 * cols), 900);
  s += fmt::format(
      "set multiplot layout 2,{} title {}\n", cols,
      gp_quoted(env + ": z per test task, projected on its first two principal components"));
  s += "set grid\nset palette defined (0 \"#440154\", 1 \"#3b528b\", 2 \"#21918c\", 3 \"#5ec962\", "
       "4 \"#fde725\")\n";
  s += fmt::format("set cbrange {}\nset cblabel {}\nset colorbox\n", cb.gp(),
                   gp_quoted(task_colour_label(env, have_params)));
  for (int row = 0; row < 2; ++row)
    for (const Column& c : columns) {
      const double total = c.pca.total_variance;
      auto pct = [&](int k) {
        const double v =
            total > 0 ? 100.0 * c.pca.variance[static_cast<std::size_t>(k)] / total : 0.0;
        return v > 0 && v < 0.05 ? std::string("<0.1%") : fmt::format("{:.1f}%", v);
      };
      s += fmt::format(
          "set title {}\n",
          gp_quoted(fmt::format("{} seed {}: {} z (last episode, run 0)", c.g->label,
                                c.run->results.seed, row == 0 ? "np_online" : "offline")));
      s += fmt::format("set xlabel {}\nset ylabel {}\n",
                       gp_quoted(fmt::format("PC1 ({} of variance)", pct(0))),
                       gp_quoted(fmt::format("PC2 ({} of variance)", pct(1))));
      s += fmt::format("set xrange {}\nset yrange {}\n", c.x.padded(0.12).gp(),
                       c.y.padded(0.12).gp());
      s += plot({fmt::format("'{}' index {} using 1:2:3 with points pt 7 ps 1.8 lc palette notitle",
                             dat, c.index[row]),
                 fmt::format("'{}' index {} using 1:2:(sprintf(\"%d\", $4)) with labels offset "
                             "char 1,0.7 font \",8\" "
                             "notitle",
                             dat, c.index[row])});
    }
  s += "unset multiplot\n";
  f.script = std::move(s);
  std::string which;
  for (const Column& c : columns)
    which += fmt::format("{}{} seed {} at iteration {}", which.empty() ? "" : "; ", c.g->label,
                         c.run->results.seed, c.run->latents.iteration);
  f.caption = fmt::format(
      "Task latents on {}: for each test task the z of the last episode of evaluation run 0 at the "
      "last "
      "evaluation in eval.jsonl ({}), projected on its first two principal components; top row "
      "np_online, "
      "bottom row offline. One PCA per algorithm (lowest seed), fitted on both rows together so "
      "the rows share "
      "axes; the axis labels give the share of the variance each component explains. Colour: {}; "
      "numbers: task "
      "indices. Tasks with distinct colours far apart mean z tells the tasks apart; np_online "
      "points far from "
      "the offline points of the same task show the context shift.",
      env, which, task_colour_label(env, have_params));
  return f;
}

}  // namespace csro::report
