// How the loader (load.cpp) and the cross-key checks (checks.cpp) report a problem: a csro::Error
// with exit code 2 naming the file, the line and column or the --set, the key, the expected form
// and what was found; and the suggestions an unknown key or table gets.
#pragma once

#include <cstddef>
#include <string>
#include <string_view>

namespace csro::config {

// Where a value came from: a file position, or a --set (then `file` is the config file named on
// the command line, so the message still says which run the override belonged to).
struct Where {
  std::string file;
  int line = 0;
  int column = 0;
  std::string set_text;              // "algo.meta_batch=8" when the value came from --set
  std::string set_option = "--set";  // or "--grid" (a sweep's grid point)
};

[[noreturn]] void fail(const Where& w, std::string key, std::string message, std::string expected,
                       std::string found);

// Levenshtein distance, to find the known name a typo meant.
std::size_t edit_distance(std::string_view a, std::string_view b);

// "unknown key", with "did you mean '...'?" when a known key is close (closest_key).
std::string unknown_key_message(std::string_view key);

}  // namespace csro::config
