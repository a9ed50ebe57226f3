// Progress of a long stage (collection, training, evaluation): a bar with rate and ETA redrawn in
// place on a terminal, plain log lines elsewhere (CI logs, files), so both stay readable.
//
//   Progress bar("train", total_steps);
//   for (...) { ...; bar.update(step + 1, "loss 0.31"); }
//   bar.finish();
#pragma once

#include <chrono>
#include <cstdint>
#include <cstdio>
#include <string>
#include <string_view>

namespace csro {

class Progress {
 public:
  // out: where to draw (stderr by default); interactive = redraw in place (default: isatty(out)).
  Progress(std::string_view stage, std::uint64_t total, std::FILE* out = stderr);
  Progress(std::string_view stage, std::uint64_t total, std::FILE* out, bool interactive);
  ~Progress();
  Progress(const Progress&) = delete;
  Progress& operator=(const Progress&) = delete;

  // Throttled: redraws at most 5 times a second on a terminal; elsewhere prints a line at every
  // 10% and at least every 30 s.
  void update(std::uint64_t done, std::string_view note = {});
  // Prints the final line (total time) once.
  void finish(std::string_view note = {});

  // "1h02m", "3m05s", "12s" (exposed for tests).
  static std::string format_duration(double seconds);
  // The line update() would print for `done` after `elapsed` seconds.
  std::string line(std::uint64_t done, double elapsed, std::string_view note) const;

 private:
  using Clock = std::chrono::steady_clock;
  void draw(std::uint64_t done, std::string_view note, bool final_line);

  std::string stage_;
  std::uint64_t total_;
  std::FILE* out_;
  bool interactive_;
  bool finished_ = false;
  Clock::time_point start_, last_draw_;
  int last_decile_ = -1;
  std::uint64_t done_ = 0;
};

}  // namespace csro
