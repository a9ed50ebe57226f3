// A directory's owner lock: flock(2) on "<dir>/csro.lock", held for the life of the DirLock. The
// kernel releases it when the holder exits in any way, SIGKILL included, so a killed run never
// leaves a stale lock behind. Everything that writes into a run directory (run, collect, sweep,
// report --out, a shared data.dir) holds it, and clears leftover temporaries only while holding it:
// a second process can then neither race the first's renames nor delete its temporaries.
//
// The file stays after release (unlinking a lock file races with its next opener); it holds the
// holder's pid and command, for the error another process gets.
#pragma once

#include <filesystem>
#include <string>

namespace csro {

class DirLock {
 public:
  enum class Wait { no, yes };

  // Creates `dir` if needed and takes its lock. Held by another process: with Wait::no, throws
  // csro::Error (exit code 1) naming the directory and the holder's pid; with Wait::yes, says on
  // stderr that it waits (and for whom), then blocks until the holder is done. `purpose` is what
  // the holder records, e.g. "csro run configs/x.toml".
  DirLock(const std::filesystem::path& dir, const std::string& purpose, Wait wait);
  ~DirLock();
  DirLock(const DirLock&) = delete;
  DirLock& operator=(const DirLock&) = delete;

  static constexpr const char* kFileName = "csro.lock";

 private:
  int fd_ = -1;
};

}  // namespace csro
