// A run directory under hostile conditions, through the csro binary: another process holding it,
// two runs started on it at once, a read-only mount, a full disk, a finished run's files swapped.
// The config is the smallest whole pipeline there is (tests/golden/point_robot_sac.toml, < 1 s).
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <signal.h>
#include <string>
#include <sys/mount.h>
#include <thread>
#include <unistd.h>
#include <vector>

#include <doctest/doctest.h>
#include <nlohmann/json.hpp>

#include "engine/core/dir_lock.hpp"
#include "tests/support/cli_run.hpp"

namespace fs = std::filesystem;

namespace {

using csro::test::Outcome;
using csro::test::quote;
using csro::test::run;
using csro::test::scratch;

const std::string kBinary = csro::test::kCsroBinary;
const std::string kConfig = std::string(CSRO_SOURCE_DIR) + "/tests/golden/point_robot_sac.toml";

std::string run_cmd(const fs::path& out, const std::string& extra = "") {
  return kBinary + " run " + quote(kConfig) + " --out " + quote(out.string()) + " --threads 1 " +
         extra;
}

bool has(const Outcome& o, const std::string& part) {
  return o.output.find(part) != std::string::npos;
}

std::vector<std::string> entries(const fs::path& dir) {
  std::vector<std::string> out;
  for (const auto& e : fs::directory_iterator(dir)) out.push_back(e.path().filename().string());
  std::sort(out.begin(), out.end());
  return out;
}

// a small filesystem mounted at `at` (tmpfs or a read-only bind), unmounted at scope exit; needs
// root, which CI has: `ok()` is false elsewhere and the caller skips with a message
class Mount {
 public:
  Mount(const fs::path& at, const char* type, const char* source, unsigned long flags,
        const char* options)
      : at_(at) {
    fs::create_directories(at);
    ok_ = ::mount(source, at.c_str(), type, flags, options) == 0;
  }
  ~Mount() {
    if (ok_) ::umount(at_.c_str());
  }
  bool ok() const { return ok_; }
  bool remount_read_only() {
    return ::mount(nullptr, at_.c_str(), nullptr, MS_REMOUNT | MS_BIND | MS_RDONLY, nullptr) == 0;
  }

 private:
  fs::path at_;
  bool ok_ = false;
};

}  // namespace

TEST_SUITE("integration") {
  TEST_CASE(
      "run directory: a held directory is refused by run, collect, sweep and report, naming the "
      "holder") {
    const fs::path finished = scratch("lock-finished");
    REQUIRE(run(run_cmd(finished)).exit_code == 0);

    const fs::path d = scratch("lock-held");
    const csro::DirLock held(d, "the test", csro::DirLock::Wait::no);
    const std::string holder = "in use by pid " + std::to_string(::getpid()) + ": the test";
    for (const std::string& cmd :
         {run_cmd(d), kBinary + " collect " + quote(kConfig) + " --out " + quote(d.string()),
          kBinary + " sweep " + quote(kConfig) + " --seeds 0 --algos csro --out " +
              quote(d.string()),
          kBinary + " report " + quote(finished.string()) + " --out " + quote(d.string())}) {
      CAPTURE(cmd);
      const Outcome o = run(cmd);
      CAPTURE(o.output);
      CHECK(o.exit_code == 1);
      CHECK(has(o, d.string()));
      CHECK(has(o, holder));
      CHECK(entries(d) ==
            std::vector<std::string>{csro::DirLock::kFileName});  // nothing else written
    }
  }

  TEST_CASE(
      "run directory: a second csro run while the first runs exits 1 naming the first's pid") {
    const fs::path d = scratch("second-run");
    // about 5 s of training, so the first is still running when the second starts
    const std::string first = run_cmd(d, "--set algo.num_iterations=60");
    std::FILE* p = ::popen(("exec " + first + " >/dev/null 2>&1 & echo $!").c_str(), "r");
    REQUIRE(p != nullptr);
    long pid = 0;
    REQUIRE(std::fscanf(p, "%ld", &pid) == 1);
    ::pclose(p);
    const std::string mark = "pid " + std::to_string(pid) + ":";
    std::string lock_text;
    for (int i = 0; i < 3000 && lock_text.find(mark) == std::string::npos;
         ++i) {  // up to 30 s on a loaded machine
      std::this_thread::sleep_for(std::chrono::milliseconds(10));
      std::ifstream in(d / csro::DirLock::kFileName);
      lock_text.assign(std::istreambuf_iterator<char>(in), {});
    }
    REQUIRE_MESSAGE(lock_text.find(mark) != std::string::npos, "the first run never took the lock");
    const Outcome second = run(run_cmd(d, "--set algo.num_iterations=60"));
    CAPTURE(second.output);
    const bool first_still_running = ::kill(static_cast<pid_t>(pid), 0) == 0;
    CHECK(second.exit_code == 1);
    CHECK(has(second, "in use by " + mark + " csro run " + kConfig));
    CHECK(first_still_running);
    // the first one (the shell's child, not ours) finishes undisturbed: results.json comes last
    for (int i = 0; i < 600 && !fs::exists(d / "results.json"); ++i)
      std::this_thread::sleep_for(std::chrono::milliseconds(100));
    CHECK(fs::exists(d / "results.json"));
  }

  TEST_CASE("run directory: two runs started together on one directory never corrupt it") {
    // the race: 4 of 5 trials failed on a shared dataset temporary before the lock
    const fs::path alone = scratch("race-alone");
    REQUIRE(run(run_cmd(alone)).exit_code == 0);
    const auto expected = csro::test::fingerprint(alone);
    for (const std::string wait : {"", "--wait-lock"}) {
      for (int trial = 0; trial < 3; ++trial) {
        CAPTURE(wait);
        CAPTURE(trial);
        const fs::path d = scratch("race");
        const fs::path log_a = d.string() + ".a", log_b = d.string() + ".b";
        const std::string both = "( " + run_cmd(d, wait) + " >" + quote(log_a.string()) +
                                 " 2>&1; echo $? >>" + quote(log_a.string()) + " ) & ( " +
                                 run_cmd(d, wait) + " >" + quote(log_b.string()) +
                                 " 2>&1; echo $? >>" + quote(log_b.string()) + " ); wait";
        REQUIRE(run(both).exit_code == 0);
        int refused = 0, ran = 0;
        for (const fs::path& log : {log_a, log_b}) {
          std::ifstream in(log);
          const std::string text(std::istreambuf_iterator<char>(in), {});
          CAPTURE(text);
          const bool ok = text.size() >= 2 && text.substr(text.size() - 2) == "0\n";
          const bool busy = text.find("in use by pid") != std::string::npos &&
                            text.substr(text.size() - 2) == "1\n";
          CHECK((ok || busy));
          refused += busy;
          ran += ok;
        }
        if (!wait.empty()) CHECK(refused == 0);  // the second waits, then finds the run finished
        CHECK(ran >= 1);
        CHECK(csro::test::fingerprint(d) == expected);  // the directory as one run alone leaves it
      }
    }
  }

  TEST_CASE(
      "run directory: a finished run re-run on a read-only mount reports it and writes nothing") {
    const fs::path src = scratch("ro-src"), at = scratch("ro-mount");
    REQUIRE(run(run_cmd(src)).exit_code == 0);
    Mount bind(at, nullptr, src.c_str(), MS_BIND, nullptr);
    if (!bind.ok() || !bind.remount_read_only()) {
      MESSAGE("cannot bind-mount read-only here (needs root): skipped");
      return;
    }
    const Outcome o = run(run_cmd(at));
    CAPTURE(o.output);
    CHECK(o.exit_code == 0);
    CHECK(has(o, "finished before; nothing to do"));
  }

  TEST_CASE(
      "run directory: csro report onto a full disk fails naming the file and leaves nothing") {
    const fs::path finished = scratch("full-finished"), at = scratch("full-mount");
    REQUIRE(run(run_cmd(finished)).exit_code == 0);
    Mount tmpfs(at, "tmpfs", "tmpfs", 0, "size=48k");
    if (!tmpfs.ok()) {
      MESSAGE("cannot mount a small tmpfs here (needs root): skipped");
      return;
    }
    const Outcome o = run(kBinary + " report " + quote(finished.string()) + " --out " +
                          quote((at / "rep").string()));
    CAPTURE(o.output);
    CHECK(o.exit_code == 1);
    CHECK(has(o, (at / "rep").string()));
    CHECK(entries(at).empty());  // not even the directory it would have made
    // with room, the same report is written whole
    const fs::path roomy = scratch("full-roomy");
    CHECK(run(kBinary + " report " + quote(finished.string()) + " --out " + quote(roomy.string()))
              .exit_code == 0);
    CHECK(fs::exists(roomy / "report.md"));
  }

  TEST_CASE("run directory: report refuses a finished run's file changed after it finished") {
    const fs::path d = scratch("swapped");
    REQUIRE(run(run_cmd(d)).exit_code == 0);
    const fs::path rep = scratch("swapped-report");
    REQUIRE(
        run(kBinary + " report " + quote(d.string()) + " --out " + quote(rep.string())).exit_code ==
        0);
    for (const char* name : {"progress.csv", "eval.jsonl"}) {
      CAPTURE(name);
      const fs::path f = d / name;
      const std::string before = [&] {
        std::ifstream in(f);
        return std::string(std::istreambuf_iterator<char>(in), {});
      }();
      {
        std::ofstream(f, std::ios::app) << before.substr(before.rfind('\n', before.size() - 2) + 1);
      }  // a row twice
      const Outcome o =
          run(kBinary + " report " + quote(d.string()) + " --out " + quote(rep.string()));
      CAPTURE(o.output);
      CHECK(o.exit_code == 2);
      CHECK(has(o, f.string()));
      CHECK(has(o, "files." + std::string(name)));
      { std::ofstream(f, std::ios::trunc) << before; }
    }
    // a results.json of a csro that recorded no digests, and no trajectories.jsonl: the missing
    // figure is said on the terminal, not only in report.md
    nlohmann::json j;
    {
      std::ifstream in(d / "results.json");
      j = nlohmann::json::parse(in);
    }
    j.erase("files");
    { std::ofstream(d / "results.json") << j.dump(2); }
    fs::remove(d / "trajectories.jsonl");
    const Outcome o =
        run(kBinary + " report " + quote(d.string()) + " --out " + quote(rep.string()));
    CAPTURE(o.output);
    CHECK(o.exit_code == 0);
    CHECK(has(o, "csro: note: no point-robot context figure"));
  }
}
