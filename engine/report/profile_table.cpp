#include "engine/report/profile_table.hpp"

#include <algorithm>
#include <cmath>
#include <string_view>

#include <fmt/format.h>

#include "engine/core/profile.hpp"
#include "engine/report/gnuplot.hpp"

namespace csro::report {
namespace {

std::string cell(const std::string& s) {
  std::string out;
  for (char c : s) {
    if (c == '|') out += '\\';
    out += c;
  }
  return out;
}

// a counter's line of the legend: what core/profile.hpp says it times
std::string what(const std::string& name) {
  for (int i = 0; i < profile::kCounters; ++i) {
    const auto c = static_cast<profile::Counter>(i);
    if (profile::name(c) == name) return std::string(profile::description(c));
  }
  if (name.rfind("stage.", 0) == 0) return "a stage of the learner before its gradient steps";
  return "(not a counter this build knows)";
}

std::string percent(double share) {
  const double pct = 100.0 * share;
  if (pct > 0 && pct < 0.005) return "< 0.01 %";
  return fmt::format("{:.{}f} %", pct, pct >= 10 ? 1 : 2);
}

std::string micros(double us) {
  return fmt::format("{:.{}f}", us, us >= 1000 ? 0 : us >= 1 ? 2 : 3);
}

std::string count(double calls) {
  return calls == std::floor(calls) ? fmt::format("{:.0f}", calls) : fmt::format("{:.1f}", calls);
}

bool profiled(const Run& r) {
  return r.has_profile && r.profile.enabled;
}

// One counter over a group's profiled runs: means over the runs that have it.
struct Row {
  std::string name;
  int runs = 0;        // profiled runs that list it
  double calls = 0;    // mean per run
  double share = 0;    // mean over those runs
  double mean_us = 0;  // mean over the runs that called it
  int called = 0;      // runs with calls > 0
};

std::vector<Row> rows_of(const Group& g) {
  std::vector<Row> rows;
  for (const Run* r : g.runs) {
    if (!profiled(*r)) continue;
    for (const ProfileCounter& c : r->profile.counters) {
      auto it =
          std::find_if(rows.begin(), rows.end(), [&](const Row& x) { return x.name == c.name; });
      if (it == rows.end()) it = rows.insert(rows.end(), Row{c.name});
      ++it->runs;
      it->calls += static_cast<double>(c.calls);
      it->share += c.share;
      if (c.calls > 0) {
        it->mean_us += c.mean_us;
        ++it->called;
      }
    }
  }
  std::vector<Row> out;
  for (Row& r : rows) {
    if (r.called == 0) continue;  // never called in any run: left out
    r.calls /= r.runs;
    r.share /= r.runs;
    r.mean_us /= r.called;
    out.push_back(std::move(r));
  }
  return out;
}

// "2" or "1, 2": the distinct values in first-seen order
template <class T>
std::string distinct(const Group& g, T (*of)(const Run&)) {
  std::vector<std::string> seen;
  for (const Run* r : g.runs)
    if (profiled(*r)) {
      const std::string v = fmt::format("{}", of(*r));
      if (std::find(seen.begin(), seen.end(), v) == seen.end()) seen.push_back(v);
    }
  std::string out;
  for (const std::string& v : seen) out += (out.empty() ? "" : ", ") + v;
  return out;
}
int threads_of(const Run& r) {
  return r.profile.threads;
}
std::string variant_of(const Run& r) {
  return r.profile.kernel_variant;
}

Figure shares_figure(const std::string& env, const std::vector<const Group*>& groups,
                     const std::vector<std::vector<Row>>& rows) {
  Figure f;
  f.stem = file_safe(env) + "_profile";
  // the counters any group called, in first-seen order, as the x categories
  std::vector<std::string> names;
  for (const auto& rs : rows)
    for (const Row& r : rs)
      if (std::find(names.begin(), names.end(), r.name) == names.end()) names.push_back(r.name);
  std::string data = "# counter";
  std::vector<std::size_t> shown;  // the groups with counters
  for (std::size_t g = 0; g < groups.size(); ++g)
    if (!rows[g].empty()) {
      shown.push_back(g);
      data += ' ';  // appended, not " " + temporary: GCC 12's -Wrestrict misfires on that
      data += file_safe(groups[g]->label);
    }
  data += "   (share of the run's wall time in %, mean over seeds; - = not recorded)\n";
  double top = 0;
  for (const std::string& n : names) {
    data += n;
    for (std::size_t g : shown) {
      const auto it =
          std::find_if(rows[g].begin(), rows[g].end(), [&](const Row& r) { return r.name == n; });
      if (it == rows[g].end()) {
        data += " -";
        continue;
      }
      data += ' ';
      data += num(100.0 * it->share);
      top = std::max(top, 100.0 * it->share);
    }
    data += "\n";
  }
  f.data = std::move(data);
  const std::string dat = f.stem + ".dat";
  std::string s = header(f.stem, env + ": profiling counters, share of the wall time", 1300, 560);
  s += fmt::format(
      "set title {}\n",
      gp_quoted(env + ": each counter's share of the run's wall time (mean over seeds)"));
  s += "set style data histograms\nset style histogram clustered gap 1\n"
       "set style fill solid 0.85 border -1\nset boxwidth 0.9\nset datafile missing \"-\"\n"
       "set grid ytics\nset key top right\nset xtics rotate by -40 scale 0 nomirror\n"
       "set bmargin 9\nset ylabel \"share of the wall time [%] (seconds summed over threads)\"\n";
  s += fmt::format("set xrange [-0.6:{}]\nset yrange [0:{}]\n",
                   num(static_cast<double>(names.size()) - 0.4), num(top > 0 ? top * 1.08 : 1.0));
  std::vector<std::string> el;
  for (std::size_t k = 0; k < shown.size(); ++k) {
    const std::size_t g = shown[k];
    el.push_back(fmt::format("{} using {}{} lc rgb \"{}\" title {}",
                             k == 0 ? "'" + dat + "'" : std::string("''"), k + 2,
                             k == 0 ? ":xtic(1)" : "", colour(g), gp_quoted(groups[g]->label)));
  }
  s += plot(el);
  f.script = std::move(s);
  f.caption = fmt::format(
      "Profiling counters on {}: each counter's seconds (summed over the threads that recorded "
      "it) over the run's wall time, mean over the seeds with profile.json, one bar per group. "
      "Counters nest (the kernels run inside stage.train, stage.eval and stage.collect, the "
      "gemms inside pool.parallel_for) and sum over threads, so the bars do not add up to 100 % "
      "and a kernel's can pass 100 % with 2 threads; the stage.* bars do not overlap.",
      env);
  return f;
}

}  // namespace

ProfileSection profile_section(const std::string& env, const std::vector<const Group*>& groups) {
  ProfileSection out;
  std::string& md = out.markdown;
  md += "\n### Profile\n";
  std::vector<std::vector<Row>> rows;
  std::vector<std::string> without;
  std::vector<std::string> legend;
  bool any = false;
  for (const Group* g : groups) {
    rows.push_back(rows_of(*g));
    int n = 0;
    for (const Run* r : g->runs) {
      if (profiled(*r)) {
        ++n;
        continue;
      }
      without.push_back(
          fmt::format("{} seed {} ({})", g->label, r->results.seed,
                      r->has_profile ? "made with CSRO_PROFILE=0" : "no profile.json"));
    }
    if (n == 0) continue;
    any = true;
    md += fmt::format("\n{} ({} seed{} with counters; threads {}; kernels {}):\n\n", cell(g->label),
                      n, n == 1 ? "" : "s", distinct(*g, &threads_of), distinct(*g, &variant_of));
    md += "| counter | calls per run | share of wall time | µs per call |\n";
    md += "|---|---:|---:|---:|\n";
    for (const Row& r : rows.back()) {
      const std::string partial = r.runs < n ? fmt::format(" (n={})", r.runs) : std::string();
      md += fmt::format("| {}{} | {} | {} | {} |\n", cell(r.name), partial, count(r.calls),
                        percent(r.share), micros(r.mean_us));
      if (std::find(legend.begin(), legend.end(), r.name) == legend.end()) legend.push_back(r.name);
    }
  }
  if (!any) {
    md +=
        "\nNo run of this env has profiling counters (profile.json: runs made before them, or "
        "with CSRO_PROFILE=0).\n";
    return out;
  }
  md +=
      "\nThe profiling counters of each run's last `csro run` invocation (profile.json), mean "
      "over the seeds that have them: calls, the counter's seconds summed over the threads that "
      "recorded it over the run's wall time, and µs per call (mean over the seeds that called "
      "it). Counters nest and sum over threads (see the figure); counters never called are left "
      "out. The counters:\n";
  for (const std::string& n : legend) md += fmt::format("- `{}`: {}\n", n, what(n));
  if (!without.empty()) {
    std::string list;
    for (const std::string& w : without) list += (list.empty() ? "" : ", ") + w;
    md += fmt::format("\nWithout profiling counters: {}.\n", list);
  }
  out.figure = shares_figure(env, groups, rows);
  return out;
}

}  // namespace csro::report
