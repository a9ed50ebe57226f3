// The benchmark harness: median of repeats after a warm-up, a list of named figures, the table.
//
// A benchmark is a callable run many times. measure() warms it up (at least 3 calls and
// warm_seconds), sizes a sample so that one sample takes about budget/samples seconds (at least
// one call), and returns the median over `samples` samples of the time per call. Medians, not
// means: the machine is shared and a preempted sample must not move the figure.
#pragma once

#include <chrono>
#include <cstdint>
#include <functional>
#include <map>
#include <regex>
#include <string>
#include <vector>

namespace csro::perf {

struct Options {
  bool quick = false;
  std::string filter;  // regex on benchmark names; empty = everything
  std::string json_path;
  bool markdown = false;
  int samples() const { return quick ? 5 : 11; }
  double budget_seconds() const { return quick ? 0.15 : 0.8; }
  double warm_seconds() const { return quick ? 0.02 : 0.1; }
};

struct Timing {
  double median_us = 0.0;
  double min_us = 0.0;
  std::int64_t calls_per_sample = 0;
};

// Keeps the optimiser from dropping a computation whose result is otherwise unused.
inline void keep(const void* p) {
  asm volatile("" : : "g"(p) : "memory");
}

Timing measure(const Options& opt, const std::function<void()>& fn);

// One figure: name -> value. Units are in the name's suffix (_us, _gflops, _pct, _x).
class Figures {
 public:
  void set(const std::string& name, double value) { values_[name] = value; }
  bool has(const std::string& name) const { return values_.count(name) != 0; }
  double get(const std::string& name) const {
    auto it = values_.find(name);
    return it == values_.end() ? 0.0 : it->second;
  }
  const std::map<std::string, double>& all() const { return values_; }

 private:
  std::map<std::string, double> values_;
};

// Plain-text table with aligned columns.
class Table {
 public:
  explicit Table(std::vector<std::string> header) : header_(std::move(header)) {}
  // returns the row's index
  std::size_t row(std::vector<std::string> cells) {
    rows_.push_back(std::move(cells));
    return rows_.size() - 1;
  }
  void set(std::size_t row, std::size_t col, std::string cell) {
    rows_.at(row).at(col) = std::move(cell);
  }
  bool empty() const { return rows_.empty(); }
  std::string str() const;       // aligned for the terminal
  std::string markdown() const;  // the same as a markdown table

 private:
  std::vector<std::string> header_;
  std::vector<std::vector<std::string>> rows_;
};

std::string fmt_num(double v, int decimals);

// Does a benchmark name pass --filter?
bool selected(const Options& opt, const std::string& name);

}  // namespace csro::perf
