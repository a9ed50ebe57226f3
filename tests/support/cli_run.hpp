// Running the csro binary from integration tests: its output and exit code, scratch folders
// under the build tree, and the sha256 fingerprint of a run directory.
#pragma once

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <string>
#include <sys/wait.h>
#include <utility>
#include <vector>

#include <doctest/doctest.h>

#include "engine/data/hash.hpp"

namespace csro::test {

namespace fs = std::filesystem;

inline const std::string kCsroBinary = std::string(CSRO_BINARY_DIR) + "/csro";

struct Outcome {
  int exit_code = -1;
  std::string output;  // stdout + stderr
};

inline std::string quote(const std::string& s) {
  return "'" + s + "'";
}

inline Outcome run(const std::string& cmd) {
  Outcome o;
  std::FILE* p = ::popen((cmd + " 2>&1").c_str(), "r");
  REQUIRE(p != nullptr);
  char buf[4096];
  while (std::size_t n = std::fread(buf, 1, sizeof buf, p)) o.output.append(buf, n);
  const int status = ::pclose(p);
  o.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
  return o;
}

inline fs::path scratch(const std::string& name) {
  const fs::path dir = fs::path(CSRO_BINARY_DIR) / "test-tmp" / ("run-" + name);
  fs::remove_all(dir);
  fs::create_directories(dir.parent_path());
  return dir;
}

// sha256 of every file that must be byte-identical between equivalent runs
inline std::vector<std::pair<std::string, std::string>> fingerprint(const fs::path& dir) {
  std::vector<std::pair<std::string, std::string>> out;
  std::vector<fs::path> files;
  for (const auto& e : fs::recursive_directory_iterator(dir))
    if (e.is_regular_file()) files.push_back(e.path());
  std::sort(files.begin(), files.end());
  for (const auto& f : files) {
    const std::string rel = fs::relative(f, dir).string();
    // wall-clock files and results.json (it carries wall time) are excluded; config.toml also
    // records util.threads and util.out_dir, which differ on purpose, so only its hash line counts
    if (rel.find("timing") != std::string::npos || fs::path(rel).filename() == "results.json")
      continue;
    if (fs::path(rel).filename() == "csro.lock") continue;  // the holder's pid, not an output
    // the profiling counters (core/profile.hpp) are wall-clock times, like timing.csv
    if (fs::path(rel).filename() == "profile.json") continue;
    if (fs::path(rel).filename() == "config.toml") {  // a sweep's runs have theirs one level down
      std::ifstream in(f);
      std::string hash_line;
      std::getline(in, hash_line);
      out.emplace_back(rel, hash_line);
      continue;
    }
    out.emplace_back(rel, csro::sha256_file(f));
  }
  return out;
}

}  // namespace csro::test
