#include "engine/report/aggregate.hpp"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <iterator>
#include <map>
#include <system_error>

#include <fmt/format.h>

#include "engine/config/value_text.hpp"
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

std::vector<std::pair<std::string, std::string>> result_keys(const config::Config& cfg) {
  config::Config copy = cfg;  // fields_of points into a mutable Config; this one is only read
  std::vector<std::pair<std::string, std::string>> out;
  for (const config::Field& f : config::fields_of(copy))
    if (f.hashed && f.key != "util.seed") out.emplace_back(f.key, config::value_text(f));
  return out;
}

namespace {

// a value as a label shows it: strings without their quotes, whole floats without ".0"
std::string label_value(const std::string& v) {
  if (v.size() >= 2 && v.front() == '"' && v.back() == '"') return v.substr(1, v.size() - 2);
  if (v.size() > 2 && v.ends_with(".0") && v.find_first_not_of("-0123456789") == v.size() - 2)
    return v.substr(0, v.size() - 2);
  return v;
}

// numbers by value, anything else as text
bool value_less(const std::string& a, const std::string& b) {
  double x = 0, y = 0;
  const auto [pa, ea] = std::from_chars(a.data(), a.data() + a.size(), x);
  const auto [pb, eb] = std::from_chars(b.data(), b.data() + b.size(), y);
  const bool na = ea == std::errc() && pa == a.data() + a.size();
  const bool nb = eb == std::errc() && pb == b.data() + b.size();
  if (na && nb && x != y) return x < y;
  if (na != nb) return na;  // numbers first
  return a < b;
}

std::string results_file(const Run& r) {
  return (r.dir / "results.json").string();
}

// The runs of one (env, algo), split by their differing keys.
std::vector<Group> split_by_config(const std::string& env, const std::string& algo,
                                   const std::vector<const Run*>& runs) {
  std::vector<std::vector<std::pair<std::string, std::string>>> values;
  std::vector<std::string> keys;  // those that differ, in schema order
  bool hashes_differ = false;
  for (const Run* r : runs) {
    hashes_differ = hashes_differ || r->results.config_hash != runs.front()->results.config_hash;
    values.push_back(r->config ? result_keys(*r->config)
                               : std::vector<std::pair<std::string, std::string>>{});
  }
  if (hashes_differ)
    for (std::size_t i = 0; i < runs.size(); ++i)
      if (!runs[i]->config)
        throw Error(
            {.file = (runs[i]->dir / "config.toml").string(),
             .expected = fmt::format("the resolved config of the run, to tell the configs of {} / "
                                     "{} apart (their config hashes differ)",
                                     env, algo),
             .found = "no such file"});
  if (hashes_differ) {
    const auto& first = values.front();
    for (std::size_t k = 0; k < first.size(); ++k) {
      bool differs = false;
      for (const auto& v : values) {
        // the same build read every config.toml, so every run lists the same keys in one order
        differs = differs || v[k].second != first[k].second;
      }
      if (differs) keys.push_back(first[k].first);
    }
  }
  // the short name of a key (after its table) unless two differing keys share it
  auto short_name = [&](const std::string& key) {
    const std::string tail = key.substr(key.find('.') + 1);
    int same = 0;
    for (const std::string& k : keys) same += k.substr(k.find('.') + 1) == tail ? 1 : 0;
    return same > 1 ? key : tail;
  };

  std::vector<Group> out;
  for (std::size_t i = 0; i < runs.size(); ++i) {
    std::vector<std::pair<std::string, std::string>> mine;
    for (const std::string& k : keys)
      for (const auto& kv : values[i])
        if (kv.first == k) mine.push_back(kv);
    auto it = std::find_if(out.begin(), out.end(), [&](const Group& g) { return g.keys == mine; });
    if (it == out.end()) {
      Group g;
      g.env = env;
      g.algo = algo;
      g.keys = mine;
      g.label = algo;
      for (const auto& [k, v] : mine) {
        // appends, not `" " + ...`: that trips a GCC 12 -Wrestrict false positive
        g.label += ' ';
        g.label += short_name(k);
        g.label += '=';
        g.label += label_value(v);
      }
      out.push_back(std::move(g));
      it = std::prev(out.end());
    }
    it->runs.push_back(runs[i]);
  }
  for (Group& g : out) {
    std::stable_sort(g.runs.begin(), g.runs.end(),
                     [](const Run* a, const Run* b) { return a->results.seed < b->results.seed; });
    for (std::size_t i = 1; i < g.runs.size(); ++i) {
      const Run& first = *g.runs[i - 1];
      const Run& r = *g.runs[i];
      const Results& res = r.results;
      if (first.results.seed != res.seed) continue;
      if (first.results.config_hash != res.config_hash)
        throw Error({.file = results_file(r),
                     .key = "config_hash",
                     .expected = fmt::format("{} as in {} (same env {}, algo {}, seed {})",
                                             first.results.config_hash, results_file(first),
                                             res.env, res.algo, res.seed),
                     .found = res.config_hash,
                     .message =
                         "two runs of different configs for the same (env, algo, seed) whose "
                         "config.toml show no differing key; report them separately"});
      throw Error({.file = results_file(r),
                   .message = fmt::format(
                       "the run (env {}, algo {}, seed {}, config {}) is also in {}; pass each "
                       "run once",
                       res.env, res.algo, res.seed, res.config_hash, results_file(first))});
    }
  }
  std::sort(out.begin(), out.end(), [](const Group& a, const Group& b) {
    for (std::size_t k = 0; k < a.keys.size() && k < b.keys.size(); ++k) {
      if (value_less(a.keys[k].second, b.keys[k].second)) return true;
      if (value_less(b.keys[k].second, a.keys[k].second)) return false;
    }
    return false;
  });
  return out;
}

}  // namespace

std::vector<Group> group_runs(const std::vector<Run>& runs) {
  std::map<std::pair<std::string, std::string>, std::vector<const Run*>> by_algo;
  for (const Run& r : runs) by_algo[{r.results.env, r.results.algo}].push_back(&r);
  std::vector<Group> out;
  for (const auto& [key, rs] : by_algo)
    for (Group& g : split_by_config(key.first, key.second, rs)) out.push_back(std::move(g));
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
