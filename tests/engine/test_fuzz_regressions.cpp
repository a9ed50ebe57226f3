// Replays what the fuzz targets found (tests/fuzz/regressions/<target>/) and their seed corpus
// (tests/fuzz/corpus/<target>/) through the targets' own entry points (tests/fuzz/fuzz_entries.hpp)
// in the ordinary build: every file must give success or a csro::Error, never another exception.
// A crash or a sanitizer report fails the run itself (the ASan build of CI step 4 runs this too).
#include <algorithm>
#include <cstdint>
#include <exception>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>
#include <typeinfo>
#include <vector>

#include <doctest/doctest.h>

#include "tests/fuzz/fuzz_entries.hpp"

#if defined(__SANITIZE_ADDRESS__)
#define CSRO_TEST_LSAN 1
#elif defined(__has_feature)
#if __has_feature(address_sanitizer)
#define CSRO_TEST_LSAN 1
#endif
#endif
#ifdef CSRO_TEST_LSAN
#include <sanitizer/lsan_interface.h>
#endif

namespace fs = std::filesystem;

// HDF5 1.10.8 trusts the lengths in a corrupt file's object headers and leaks a few bytes on
// some of them, all inside H5Fopen (regressions/README.md). In production that is harmless
// (malloc returns NULL or overcommits, the open fails, csro::Error), but under ASan (the
// sanitizer build of CI step 4) SIZE_MAX aborts and 4 GiB takes seconds. So, as in
// fuzz_dataset.cpp, this binary's ASan lets malloc return NULL above 2 GiB (no test needs more),
// and the dataset inputs are replayed with leak checking off.
#ifdef CSRO_TEST_LSAN
extern "C" const char* __asan_default_options() {
  return "allocator_may_return_null=1:max_allocation_size_mb=2048";
}
#endif

namespace {

using Entry = void (*)(csro::fuzz::Bytes);

void dataset_input_lsan_off(csro::fuzz::Bytes in) {
#ifdef CSRO_TEST_LSAN
  __lsan::ScopedDisabler no_leak_checks;
#endif
  csro::fuzz::dataset_input(in);
}

struct Target {
  const char* name;
  Entry entry;
};
constexpr Target kTargets[] = {{"config", csro::fuzz::config_input},
                               {"dataset", dataset_input_lsan_off},
                               {"checkpoint", csro::fuzz::checkpoint_input},
                               {"report", csro::fuzz::report_input}};

std::vector<fs::path> files_in(const fs::path& dir) {
  std::vector<fs::path> out;
  std::error_code ec;
  if (!fs::is_directory(dir, ec)) return out;
  for (const fs::directory_entry& e : fs::directory_iterator(dir))
    if (e.is_regular_file() && e.path().filename() != "README.md") out.push_back(e.path());
  std::sort(out.begin(), out.end());
  return out;
}

std::vector<std::uint8_t> bytes_of(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

// "" when the entry point returned (success or a csro::Error), else what escaped
std::string escaped(Entry entry, const std::vector<std::uint8_t>& input) {
  try {
    entry(input);
  } catch (const std::exception& e) {
    return std::string(typeid(e).name()) + ": " + e.what();
  } catch (...) {
    return "an exception of unknown type";
  }
  return "";
}

// replays every file of <tree>/<target>/; returns how many there were
int replay(const char* tree) {
  int count = 0;
  for (const Target& t : kTargets) {
    for (const fs::path& f :
         files_in(fs::path(CSRO_SOURCE_DIR) / "tests" / "fuzz" / tree / t.name)) {
      CAPTURE(f.string());
      CHECK(escaped(t.entry, bytes_of(f)) == "");
      ++count;
    }
  }
  return count;
}

}  // namespace

TEST_SUITE("unit") {
  TEST_CASE("fuzz regressions: every saved reproducer gives success or a csro::Error") {
    const int n = replay("regressions");
    MESSAGE(n, " reproducers replayed");
  }

  TEST_CASE("fuzz seed corpus: every seed gives success or a csro::Error") {
    CHECK(replay("corpus") > 0);
  }
}
