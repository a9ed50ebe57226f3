#include "engine/report/aggregate.hpp"

#include <algorithm>
#include <cmath>
#include <map>
#include <tuple>

#include <fmt/format.h>

#include "engine/core/error.hpp"

namespace csro::report {

MeanStd mean_std(std::span<const double> values) {
  MeanStd m;
  m.n = static_cast<int>(values.size());
  if (values.empty()) return m;
  double sum = 0;
  for (double v : values) sum += v;
  m.mean = sum / static_cast<double>(values.size());
  if (values.size() < 2) return m;
  double sq = 0;  // two-pass, so large means do not cancel the spread away
  for (double v : values) sq += (v - m.mean) * (v - m.mean);
  m.std = std::sqrt(sq / static_cast<double>(values.size() - 1));
  return m;
}

std::vector<Group> group_runs(const std::vector<Run>& runs) {
  std::map<std::tuple<std::string, std::string, std::int64_t>, const Run*> seen;
  std::map<std::pair<std::string, std::string>, Group> groups;
  for (const Run& r : runs) {
    const Results& res = r.results;
    const auto [it, fresh] = seen.emplace(std::make_tuple(res.env, res.algo, res.seed), &r);
    if (!fresh) {
      const Run& first = *it->second;
      const std::string here = (r.dir / "results.json").string(),
                        there = (first.dir / "results.json").string();
      if (first.results.config_hash != res.config_hash)
        throw Error(
            {.file = here,
             .key = "config_hash",
             .expected = fmt::format("{} as in {} (same env {}, algo {}, seed {})",
                                     first.results.config_hash, there, res.env, res.algo, res.seed),
             .found = res.config_hash,
             .message = "two runs of different configs for the same (env, algo, seed); report them "
                        "separately"});
      throw Error({.file = here,
                   .message = fmt::format(
                       "the run (env {}, algo {}, seed {}, config {}) is also in {}; pass each "
                       "run once",
                       res.env, res.algo, res.seed, res.config_hash, there)});
    }
    Group& g = groups[{res.env, res.algo}];
    g.env = res.env;
    g.algo = res.algo;
    g.runs.push_back(&r);
  }
  std::vector<Group> out;
  for (auto& [key, g] : groups) {
    std::sort(g.runs.begin(), g.runs.end(),
              [](const Run* a, const Run* b) { return a->results.seed < b->results.seed; });
    out.push_back(std::move(g));
  }
  return out;
}

std::vector<std::pair<std::string, std::vector<const Group*>>> by_env(
    const std::vector<Group>& groups) {
  std::vector<std::pair<std::string, std::vector<const Group*>>> out;
  for (const Group& g : groups) {
    if (out.empty() || out.back().first != g.env)
      out.emplace_back(g.env, std::vector<const Group*>{});
    out.back().second.push_back(&g);
  }
  return out;
}

Band curve_band(const Group& g, int protocol) {
  const auto p = static_cast<std::size_t>(protocol);
  // the steps every seed evaluated at (in the first seed's order)
  std::vector<std::int64_t> steps;
  for (const auto& [s, v] : g.runs.front()->curves.by_protocol[p]) steps.push_back(s);
  for (const Run* r : g.runs) {
    std::vector<std::int64_t> mine;
    for (const auto& [s, v] : r->curves.by_protocol[p]) mine.push_back(s);
    std::erase_if(steps, [&](std::int64_t s) {
      return std::find(mine.begin(), mine.end(), s) == mine.end();
    });
  }
  if (steps.empty())
    throw Error(
        {.file = (g.runs.front()->dir / "progress.csv").string(),
         .key = std::string(kProgressColumns[p]),
         .expected = fmt::format("an evaluated training-step count shared by every seed of {} / {}",
                                 g.env, g.algo),
         .found = "none in common"});
  Band b;
  std::vector<double> values;
  for (std::int64_t s : steps) {
    values.clear();
    for (const Run* r : g.runs) {
      const auto& c = r->curves.by_protocol[p];
      // the last row with this step count wins (a resumed run may repeat one)
      const auto it =
          std::find_if(c.rbegin(), c.rend(), [&](const auto& sv) { return sv.first == s; });
      values.push_back(it->second);
    }
    const MeanStd m = mean_std(values);
    b.steps.push_back(s);
    b.mean.push_back(m.mean);
    b.std.push_back(m.std);
  }
  return b;
}

Summary summarize(const Group& g) {
  Summary s;
  s.n = static_cast<int>(g.runs.size());
  std::vector<double> v;
  for (int p = 0; p < kNumProtocols; ++p) {
    v.clear();
    for (const Run* r : g.runs) v.push_back(r->results.test_return[static_cast<std::size_t>(p)]);
    s.final[static_cast<std::size_t>(p)] = mean_std(v);
  }
  v.clear();
  for (const Run* r : g.runs)
    v.push_back(r->results.test_return[kOffline] - r->results.test_return[kNpOnline]);
  s.gap = mean_std(v);
  v.clear();
  for (const Run* r : g.runs) v.push_back(r->results.wall_seconds);
  s.wall = mean_std(v);
  std::vector<std::string> names;
  for (const Run* r : g.runs)
    for (const auto& [name, sec] : r->results.stage_seconds)
      if (std::find(names.begin(), names.end(), name) == names.end()) names.push_back(name);
  for (const std::string& name : names) {
    v.clear();
    for (const Run* r : g.runs)
      for (const auto& [n, sec] : r->results.stage_seconds)
        if (n == name) v.push_back(sec);
    s.stages.emplace_back(name, mean_std(v));  // over the seeds that have the stage
  }
  s.iteration_min = s.iteration_max = g.runs.front()->results.iteration;
  for (const Run* r : g.runs) {
    s.iteration_min = std::min(s.iteration_min, r->results.iteration);
    s.iteration_max = std::max(s.iteration_max, r->results.iteration);
  }
  return s;
}

}  // namespace csro::report
