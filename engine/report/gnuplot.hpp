// The small gnuplot vocabulary the figures of `csro report` and `csro compare` share: script
// header (pngcairo when available), plot lists, quoting, number format, axis ranges and the
// `index`-addressed data blocks of NAME.dat.
#pragma once

#include <algorithm>
#include <cmath>
#include <iterator>
#include <limits>
#include <string>
#include <string_view>
#include <vector>

#include <fmt/format.h>

namespace csro::report {

// one colour per algo, in group order (matplotlib's tab10, colour-blind friendlier than rgb)
inline constexpr const char* kColours[] = {"#1f77b4", "#d62728", "#2ca02c", "#9467bd",
                                           "#8c564b", "#e377c2", "#17becf", "#bcbd22"};
inline const char* colour(std::size_t i) {
  return kColours[i % std::size(kColours)];
}

// a gnuplot double-quoted string
inline std::string gp_quoted(std::string_view s) {
  std::string out = "\"";
  for (char c : s) {
    if (c == '"' || c == '\\') out += '\\';
    out += c;
  }
  return out + "\"";
}

inline std::string num(double x) {
  return fmt::format("{:.9g}", x);
}

struct Range {
  double lo = std::numeric_limits<double>::infinity();
  double hi = -std::numeric_limits<double>::infinity();
  void add(double v) {
    lo = std::min(lo, v);
    hi = std::max(hi, v);
  }
  // widened by `frac` of the span on each side; a flat range gets a visible height
  Range padded(double frac) const {
    if (!(hi >= lo)) return {-1, 1};
    const double span = hi - lo;
    if (span <= 1e-9 * std::max(1.0, std::abs(lo) + std::abs(hi))) {
      const double half = std::max(0.05 * std::abs(lo), 0.5);
      return {lo - half, hi + half};
    }
    return {lo - frac * span, hi + frac * span};
  }
  std::string gp() const { return fmt::format("[{:.9g}:{:.9g}]", lo, hi); }
};

// data blocks for `index`: each one a comment line, rows, two blank lines
struct Blocks {
  std::string text;
  int count = 0;
  int add(const std::string& comment, const std::string& rows) {
    text += "# " + comment + "\n" + rows + "\n\n";
    return count++;
  }
};

inline std::string header(const std::string& stem, const std::string& what, int width, int height) {
  return fmt::format(
      "# {}\n"
      "# written by csro; re-render in this directory with: gnuplot {}.gp\n"
      "if (strstrt(GPVAL_TERMINALS, \"pngcairo\") > 0) {{\n"
      "  set terminal pngcairo noenhanced size {},{} font \"sans,10\"\n"
      "}} else {{\n"
      "  set terminal png noenhanced size {},{}\n"
      "}}\n"
      "set output '{}.png'\n"
      "set encoding utf8\n",
      what, stem, width, height, width, height, stem);
}

// "plot a, \ b, \ c" from the elements
inline std::string plot(const std::vector<std::string>& elements) {
  std::string out = "plot ";
  for (std::size_t i = 0; i < elements.size(); ++i) out += (i ? ", \\\n     " : "") + elements[i];
  return out + "\n";
}

}  // namespace csro::report
