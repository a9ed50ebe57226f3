#include "engine/core/progress.hpp"

#include <algorithm>
#include <cmath>
#include <iterator>
#include <unistd.h>

#include <fmt/format.h>

namespace csro {

Progress::Progress(std::string_view stage, std::uint64_t total, std::FILE* out)
    : Progress(stage, total, out, out && isatty(fileno(out)) == 1) {}

Progress::Progress(std::string_view stage, std::uint64_t total, std::FILE* out, bool interactive)
    : stage_(stage),
      total_(total),
      out_(out),
      interactive_(interactive),
      start_(Clock::now()),
      last_draw_(start_ - std::chrono::hours(1)) {}

Progress::~Progress() {
  if (!finished_ && interactive_ && out_) std::fputc('\n', out_);  // leave the cursor on a new line
}

std::string Progress::format_duration(double seconds) {
  if (!std::isfinite(seconds) || seconds < 0) return "?";
  const auto s = static_cast<long long>(seconds + 0.5);
  if (s >= 3600) return fmt::format("{}h{:02d}m", s / 3600, static_cast<int>(s % 3600 / 60));
  if (s >= 60) return fmt::format("{}m{:02d}s", s / 60, static_cast<int>(s % 60));
  return fmt::format("{}s", s);
}

std::string Progress::line(std::uint64_t done, double elapsed, std::string_view note) const {
  const double frac =
      total_ ? std::min(1.0, static_cast<double>(done) / static_cast<double>(total_)) : 1.0;
  const double rate = elapsed > 0 ? static_cast<double>(done) / elapsed : 0.0;
  const double eta = done > 0 ? elapsed * (static_cast<double>(total_ - std::min(done, total_)) /
                                           static_cast<double>(done))
                              : NAN;
  std::string bar;
  if (interactive_) {
    constexpr int kWidth = 24;
    const int filled = static_cast<int>(frac * kWidth);
    bar = fmt::format("[{:#<{}}{:.<{}}] ", "", filled, "", kWidth - filled);
  }
  std::string out =
      fmt::format("{} {}{:5.1f}% {}/{} {:.1f}/s elapsed {} eta {}", stage_, bar, 100.0 * frac, done,
                  total_, rate, format_duration(elapsed), format_duration(eta));
  if (!note.empty()) fmt::format_to(std::back_inserter(out), " | {}", note);
  return out;
}

void Progress::draw(std::uint64_t done, std::string_view note, bool final_line) {
  const double elapsed = std::chrono::duration<double>(Clock::now() - start_).count();
  const std::string text = line(done, elapsed, note);
  if (interactive_) {
    std::fprintf(out_, "\r\033[K%s%s", text.c_str(), final_line ? "\n" : "");
  } else {
    std::fprintf(out_, "%s\n", text.c_str());
  }
  std::fflush(out_);
}

void Progress::update(std::uint64_t done, std::string_view note) {
  if (!out_ || finished_) return;
  done_ = done;
  const auto now = Clock::now();
  if (interactive_) {
    if (now - last_draw_ < std::chrono::milliseconds(200)) return;
  } else {
    const int decile = total_ ? static_cast<int>(10 * std::min(done, total_) / total_) : 10;
    if (decile == last_decile_ && now - last_draw_ < std::chrono::seconds(30)) return;
    last_decile_ = decile;
  }
  last_draw_ = now;
  draw(done, note, false);
}

void Progress::finish(std::string_view note) {
  if (!out_ || finished_) return;
  finished_ = true;
  draw(std::max(done_, total_), note, true);
}

}  // namespace csro
