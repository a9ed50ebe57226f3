#include <cstdio>
#include <string>

#include <doctest/doctest.h>

#include "engine/core/progress.hpp"

namespace {
std::string read_all(std::FILE* f) {
  std::rewind(f);
  std::string out;
  char buf[256];
  while (std::size_t n = std::fread(buf, 1, sizeof buf, f)) out.append(buf, n);
  return out;
}
}  // namespace

TEST_SUITE("unit") {
  TEST_CASE("progress: durations read like a person writes them") {
    CHECK(csro::Progress::format_duration(12.2) == "12s");
    CHECK(csro::Progress::format_duration(185) == "3m05s");
    CHECK(csro::Progress::format_duration(3720) == "1h02m");
    CHECK(csro::Progress::format_duration(-1) == "?");
  }

  TEST_CASE("progress: the line has the stage - percent - counts - rate and ETA") {
    csro::Progress p("collect", 200, nullptr, false);
    const std::string l = p.line(50, 10.0, "task 3");
    CHECK(l.find("collect") == 0);
    CHECK(l.find("25.0%") != std::string::npos);
    CHECK(l.find("50/200") != std::string::npos);
    CHECK(l.find("5.0/s") != std::string::npos);
    CHECK(l.find("eta 30s") != std::string::npos);  // 150 left at 5/s
    CHECK(l.find("| task 3") != std::string::npos);
  }

  TEST_CASE("progress: off a terminal it prints plain lines at each tenth and a final line") {
    std::FILE* f = std::tmpfile();
    REQUIRE(f != nullptr);
    {
      csro::Progress p("train", 100, f, false);
      for (int i = 1; i <= 100; ++i) p.update(static_cast<std::uint64_t>(i));
      p.finish("done");
    }
    const std::string text = read_all(f);
    std::fclose(f);
    int lines = 0;
    for (char c : text) lines += c == '\n';
    CHECK(lines == 12);  // one line per decile 0..10 (11) + the final line
    CHECK(text.find('\r') == std::string::npos);
    CHECK(text.find("100/100") != std::string::npos);
    CHECK(text.find("| done") != std::string::npos);
  }
}
