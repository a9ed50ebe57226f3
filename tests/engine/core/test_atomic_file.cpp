// write_file_atomic: complete files, no temporaries left behind, clear errors (exit code 1).
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <sys/stat.h>
#include <unistd.h>

#include <doctest/doctest.h>

#include "engine/core/atomic_file.hpp"
#include "engine/core/error.hpp"

namespace fs = std::filesystem;

namespace {

std::string slurp(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

int count_entries(const fs::path& dir) {
  int n = 0;
  for ([[maybe_unused]] const auto& e : fs::directory_iterator(dir)) ++n;
  return n;
}

struct Scratch {
  fs::path dir = fs::temp_directory_path() / ("csro-atomic-" + std::to_string(::getpid()));
  Scratch() {
    fs::remove_all(dir);
    fs::create_directories(dir);
  }
  ~Scratch() {
    std::error_code ec;
    fs::permissions(dir, fs::perms::owner_all, ec);
    fs::remove_all(dir, ec);
  }
};

}  // namespace

TEST_SUITE("unit") {
  TEST_CASE("atomic file: stale temporaries of a killed writer are removed and nothing else") {
    Scratch s;
    for (const char* name : {"latest.ckpt.tmp.4242", "task_00.h5.tmp", "progress.csv", "notes.tmpl",
                             "a.tmp.12x", "keep.tmp.txt"})
      std::ofstream(s.dir / name) << "x";
    CHECK(csro::remove_stale_temporaries(s.dir) == 2);
    CHECK_FALSE(fs::exists(s.dir / "latest.ckpt.tmp.4242"));
    CHECK_FALSE(fs::exists(s.dir / "task_00.h5.tmp"));
    CHECK(fs::exists(s.dir / "progress.csv"));
    CHECK(fs::exists(s.dir / "notes.tmpl"));
    CHECK(fs::exists(s.dir / "a.tmp.12x"));
    CHECK(fs::exists(s.dir / "keep.tmp.txt"));
    CHECK(csro::remove_stale_temporaries(s.dir / "missing") == 0);
  }

  TEST_CASE("atomic file: writes and replaces whole files and leaves no temporary") {
    Scratch s;
    const fs::path p = s.dir / "out.bin";
    std::string big(1 << 20, '\0');
    for (std::size_t i = 0; i < big.size(); ++i) big[i] = static_cast<char>(i * 7 + 3);
    csro::write_file_atomic(p, big);
    CHECK(slurp(p) == big);
    csro::write_file_atomic(p, "short");
    CHECK(slurp(p) == "short");
    csro::write_file_atomic(s.dir / "empty", "");
    CHECK(fs::file_size(s.dir / "empty") == 0);
    CHECK(count_entries(s.dir) == 2);  // out.bin and empty, no "*.tmp.<pid>"
  }

  TEST_CASE("atomic file: an unwritable place is a clear error and writes nothing") {
    Scratch s;
    // a parent that is a regular file fails even for root
    const fs::path file = s.dir / "notadir";
    csro::write_file_atomic(file, "x");
    const fs::path bad = file / "out.toml";
    try {
      csro::write_file_atomic(bad, "data");
      FAIL("no error for a path under a regular file");
    } catch (const csro::Error& e) {
      CHECK(e.exit_code() == 1);
      CHECK(e.info().file == bad.string());
      CHECK(std::string(e.what()).find("cannot write") != std::string::npos);
    }
    CHECK(count_entries(s.dir) == 1);

    // a read-only directory (only meaningful when not running as root)
    if (::geteuid() != 0) {
      const fs::path ro = s.dir / "ro";
      fs::create_directories(ro);
      fs::permissions(ro, fs::perms::owner_read | fs::perms::owner_exec);
      CHECK_THROWS_AS(csro::write_file_atomic(ro / "x", "data"), csro::Error);
      fs::permissions(ro, fs::perms::owner_all);
      CHECK(count_entries(ro) == 0);
    }

    // the target exists as a directory: the rename fails and the temporary is removed
    const fs::path dir_target = s.dir / "target";
    fs::create_directories(dir_target / "inside");
    CHECK_THROWS_AS(csro::write_file_atomic(dir_target, "data"), csro::Error);
    int temporaries = 0;
    for (const auto& e : fs::directory_iterator(s.dir))
      if (e.path().filename().string().find(".tmp.") != std::string::npos) ++temporaries;
    CHECK(temporaries == 0);
    CHECK(fs::is_directory(dir_target / "inside"));
  }
}
