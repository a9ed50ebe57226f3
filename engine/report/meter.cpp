#include "engine/report/meter.hpp"

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <limits>

#include <fmt/format.h>

#include "engine/core/error.hpp"

namespace csro::report {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

double sq_dist(const ZVec& a, const ZVec& b) {
  double s = 0;
  for (std::size_t i = 0; i < a.size(); ++i) s += (a[i] - b[i]) * (a[i] - b[i]);
  return s;
}

void check_width(const ZVec& z, std::size_t width, const char* what) {
  if (z.size() != width)
    throw Error({.key = what,
                 .expected = fmt::format("latents of {} numbers", width),
                 .found = fmt::format("{} numbers", z.size())});
}

// sum over dims of the sample variance (denominator n - 1) of `zs`; NaN for n < 2
double summed_variance(const std::vector<ZVec>& zs) {
  if (zs.size() < 2) return kNaN;
  const ZVec m = centroid(zs);
  double ss = 0;
  for (const ZVec& z : zs) ss += sq_dist(z, m);
  return ss / static_cast<double>(zs.size() - 1);
}

}  // namespace

ZVec centroid(const std::vector<ZVec>& zs) {
  if (zs.empty()) throw Error({.key = "z", .expected = "at least one latent", .found = "none"});
  ZVec m(zs.front().size(), 0.0);
  for (const ZVec& z : zs) {
    check_width(z, m.size(), "z");
    for (std::size_t i = 0; i < m.size(); ++i) m[i] += z[i];
  }
  for (double& v : m) v /= static_cast<double>(zs.size());
  return m;
}

double identification(const std::vector<ZVec>& centroids, const ZByTask& z) {
  if (centroids.size() < 2 || z.size() != centroids.size()) return kNaN;
  std::size_t hits = 0, total = 0;
  for (std::size_t t = 0; t < z.size(); ++t)
    for (const ZVec& zr : z[t]) {
      check_width(zr, centroids[t].size(), "z");
      const double own = sq_dist(zr, centroids[t]);
      bool nearest = true;
      for (std::size_t u = 0; u < centroids.size() && nearest; ++u)
        if (u != t && !(own < sq_dist(zr, centroids[u]))) nearest = false;
      hits += nearest ? 1 : 0;
      ++total;
    }
  return total == 0 ? kNaN : static_cast<double>(hits) / static_cast<double>(total);
}

double variance_ratio(const ZByTask& z) {
  if (z.size() < 2) return kNaN;
  std::vector<ZVec> means;
  double within = 0;
  for (const std::vector<ZVec>& runs : z) {
    if (runs.size() < 2) return kNaN;
    means.push_back(centroid(runs));
    within += summed_variance(runs);
  }
  within /= static_cast<double>(z.size());
  const double between = summed_variance(means);
  if (!(within > 0)) return kNaN;
  return between / within;
}

double eta_squared(const std::vector<std::vector<ZVec>>& by_label) {
  if (by_label.size() < 2) return kNaN;
  std::vector<ZVec> all;
  for (const auto& draws : by_label) {
    if (draws.empty()) return kNaN;
    all.insert(all.end(), draws.begin(), draws.end());
  }
  const ZVec mean = centroid(all);
  double total = 0, between = 0;
  for (const ZVec& z : all) total += sq_dist(z, mean);
  for (const auto& draws : by_label)
    between += static_cast<double>(draws.size()) * sq_dist(centroid(draws), mean);
  if (!(total > 0)) return kNaN;
  return std::clamp(between / total, 0.0, 1.0);  // rounding may put it a hair outside
}

double label_leak(const std::vector<std::vector<std::vector<ZVec>>>& by_task_label) {
  double sum = 0;
  int n = 0;
  for (const auto& task : by_task_label) {
    const double e = eta_squared(task);
    if (std::isnan(e)) continue;
    sum += e;
    ++n;
  }
  return n == 0 ? kNaN : sum / n;
}

double distance_ratio(const std::vector<ZVec>& centroids, const ZByTask& z) {
  if (centroids.size() < 2 || z.size() != centroids.size()) return kNaN;
  double spacing = 0;
  std::size_t pairs = 0;
  for (std::size_t t = 0; t < centroids.size(); ++t)
    for (std::size_t u = t + 1; u < centroids.size(); ++u) {
      check_width(centroids[u], centroids[t].size(), "centroid");
      spacing += std::sqrt(sq_dist(centroids[t], centroids[u]));
      ++pairs;
    }
  spacing /= static_cast<double>(pairs);
  double dist = 0;
  std::size_t n = 0;
  for (std::size_t t = 0; t < z.size(); ++t)
    for (const ZVec& zr : z[t]) {
      check_width(zr, centroids[t].size(), "z");
      dist += std::sqrt(sq_dist(zr, centroids[t]));
      ++n;
    }
  if (n == 0 || !(spacing > 0)) return kNaN;
  return (dist / static_cast<double>(n)) / spacing;
}

RunMeter measure_run(const Run& run) {
  RunMeter m;
  // the centroids in eval.jsonl's task order (load_run checked that latents.jsonl has every task)
  std::vector<ZVec> centroids;
  std::vector<std::vector<std::vector<ZVec>>> by_label;
  if (run.has_probe)
    for (const TaskLatent& t : run.latents.tasks)
      for (const TaskDraws& d : run.probe.tasks)
        if (d.task == t.task) {
          centroids.push_back(centroid(d.offline));
          auto& labels = by_label.emplace_back();
          for (const LabelDraws& l : d.labels) labels.push_back(l.z);
        }
  const bool have_centroids = run.has_probe && centroids.size() == run.latents.tasks.size();
  for (int p = 0; p < kNumProtocols; ++p) {
    const auto pi = static_cast<std::size_t>(p);
    ZByTask z;
    bool complete = true;
    for (const TaskLatent& t : run.latents.tasks) {
      z.push_back(t.runs[pi]);
      complete = complete && !t.runs[pi].empty();
    }
    m.variance_ratio[pi] = complete ? variance_ratio(z) : kNaN;
    m.identification[pi] = complete && have_centroids ? identification(centroids, z) : kNaN;
    m.distance_ratio[pi] = complete && have_centroids ? distance_ratio(centroids, z) : kNaN;
  }
  m.leak = run.has_probe ? label_leak(by_label) : kNaN;
  return m;
}

}  // namespace csro::report
