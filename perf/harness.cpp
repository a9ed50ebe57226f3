#include "perf/harness.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <sstream>

namespace csro::perf {
namespace {
using Clock = std::chrono::steady_clock;

double seconds_since(Clock::time_point t0) {
  return std::chrono::duration<double>(Clock::now() - t0).count();
}
}  // namespace

Timing measure(const Options& opt, const std::function<void()>& fn) {
  // warm-up: caches, page faults, thread-pool wake-up, and a first estimate of one call
  int warm_calls = 0;
  const auto w0 = Clock::now();
  do {
    fn();
    ++warm_calls;
  } while (warm_calls < 3 || seconds_since(w0) < opt.warm_seconds());
  const double per_call = seconds_since(w0) / warm_calls;

  // very slow calls (the ref variant on big shapes) get fewer samples, never fewer than 3
  int samples = opt.samples();
  const double max_seconds = 4.0 * opt.budget_seconds();
  if (per_call * samples > max_seconds)
    samples = std::max(3, static_cast<int>(max_seconds / per_call) | 1);
  const double sample_seconds = opt.budget_seconds() / samples;
  const auto calls = static_cast<std::int64_t>(
      std::max(1.0, std::ceil(sample_seconds / std::max(per_call, 1e-9))));

  std::vector<double> us(static_cast<std::size_t>(samples));
  for (int s = 0; s < samples; ++s) {
    const auto t0 = Clock::now();
    for (std::int64_t c = 0; c < calls; ++c) fn();
    us[static_cast<std::size_t>(s)] = seconds_since(t0) * 1e6 / static_cast<double>(calls);
  }
  std::sort(us.begin(), us.end());
  Timing t;
  t.median_us = us[us.size() / 2];
  t.min_us = us.front();
  t.calls_per_sample = calls;
  return t;
}

std::string fmt_num(double v, int decimals) {
  if (!std::isfinite(v)) return "-";
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.*f", decimals, v);
  return buf;
}

bool selected(const Options& opt, const std::string& name) {
  if (opt.filter.empty()) return true;
  return std::regex_search(name, std::regex(opt.filter));
}

std::string Table::str() const {
  std::vector<std::size_t> width(header_.size(), 0);
  auto widen = [&](const std::vector<std::string>& r) {
    for (std::size_t i = 0; i < r.size() && i < width.size(); ++i)
      width[i] = std::max(width[i], r[i].size());
  };
  widen(header_);
  for (const auto& r : rows_) widen(r);
  std::ostringstream out;
  auto line = [&](const std::vector<std::string>& r) {
    for (std::size_t i = 0; i < width.size(); ++i) {
      const std::string cell = i < r.size() ? r[i] : "";
      // first column left-aligned (names), the rest right-aligned (numbers)
      if (i == 0)
        out << cell << std::string(width[i] - cell.size(), ' ');
      else
        out << "  " << std::string(width[i] - cell.size(), ' ') << cell;
    }
    out << '\n';
  };
  line(header_);
  std::size_t total = 0;
  for (auto w : width) total += w + 2;
  out << std::string(total - 2, '-') << '\n';
  for (const auto& r : rows_) line(r);
  return out.str();
}

std::string Table::markdown() const {
  std::ostringstream out;
  auto line = [&](const std::vector<std::string>& r) {
    out << '|';
    for (std::size_t i = 0; i < header_.size(); ++i)
      out << ' ' << (i < r.size() ? r[i] : "") << " |";
    out << '\n';
  };
  line(header_);
  out << '|';
  for (std::size_t i = 0; i < header_.size(); ++i) out << (i == 0 ? " --- |" : " ---: |");
  out << '\n';
  for (const auto& r : rows_) line(r);
  return out.str();
}

}  // namespace csro::perf
