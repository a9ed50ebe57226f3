// DirLock: one holder per directory across threads and processes, released by the kernel when the
// holder dies (SIGKILL included), waiting on request.
#include <atomic>
#include <chrono>
#include <signal.h>
#include <string>
#include <sys/wait.h>
#include <thread>
#include <unistd.h>

#include <doctest/doctest.h>

#include "engine/core/dir_lock.hpp"
#include "tests/support/error_text.hpp"
#include "tests/support/temp_dir.hpp"

using csro::DirLock;
using csro::test::catch_error;

TEST_SUITE("unit") {
  TEST_CASE("dir lock: a second holder is refused naming the first one's pid, then gets it") {
    csro::test::TempDir dir("lock-second");
    const auto run = dir / "run";
    {
      const DirLock first(run, "csro run first.toml", DirLock::Wait::no);
      CHECK(std::filesystem::is_directory(run));  // created
      const auto e = catch_error(
          [&] { const DirLock second(run, "csro run second.toml", DirLock::Wait::no); });
      CAPTURE(e.text);
      CHECK(e.thrown);
      CHECK(e.exit_code == 1);
      CHECK(e.has(run.string()));
      CHECK(e.has("in use by pid " + std::to_string(::getpid()) + ": csro run first.toml"));
      CHECK(e.has("--wait-lock"));
    }
    const DirLock again(run, "csro run second.toml", DirLock::Wait::no);  // released with `first`
  }

  TEST_CASE("dir lock: Wait::yes blocks until the holder lets go") {
    csro::test::TempDir dir("lock-wait");
    auto first = std::make_unique<DirLock>(dir.path(), "holder", DirLock::Wait::no);
    std::atomic<bool> acquired{false};
    std::thread waiter([&] {
      const DirLock second(dir.path(), "waiter", DirLock::Wait::yes);
      acquired = true;
    });
    std::this_thread::sleep_for(std::chrono::milliseconds(200));
    CHECK(!acquired);  // still held by `first`
    first.reset();
    waiter.join();
    CHECK(acquired);
  }

  TEST_CASE("dir lock: a SIGKILLed holder leaves no stale lock") {
    csro::test::TempDir dir("lock-kill");
    int ready[2];
    REQUIRE(::pipe(ready) == 0);
    const pid_t child = ::fork();
    REQUIRE(child >= 0);
    if (child == 0) {
      try {
        const DirLock held(dir.path(), "child", DirLock::Wait::no);
        (void)!::write(ready[1], "x", 1);
        for (;;) ::pause();
      } catch (...) {
        ::_exit(3);
      }
    }
    char c = 0;
    REQUIRE(::read(ready[0], &c, 1) == 1);
    const auto e =
        catch_error([&] { const DirLock mine(dir.path(), "parent", DirLock::Wait::no); });
    CAPTURE(e.text);
    CHECK(e.has("in use by pid " + std::to_string(child) + ": child"));
    ::kill(child, SIGKILL);
    int status = 0;
    ::waitpid(child, &status, 0);
    CHECK(WIFSIGNALED(status));
    const DirLock mine(dir.path(), "parent", DirLock::Wait::no);  // the kernel released it
    ::close(ready[0]);
    ::close(ready[1]);
  }

  TEST_CASE("dir lock: a directory that cannot be made is a clear error") {
    csro::test::TempDir dir("lock-bad");
    csro::test::write_bytes(dir / "file", "x");
    const auto e =
        catch_error([&] { const DirLock l(dir / "file" / "run", "x", DirLock::Wait::no); });
    CAPTURE(e.text);
    CHECK(e.exit_code == 1);
    CHECK(e.has((dir / "file" / "run").string()));
    CHECK(e.has("cannot create the directory"));
  }
}
