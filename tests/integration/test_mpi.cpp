// Collection and sweeps over MPI ranks (mpirun, Open MPI) give the bytes of one process, and a
// sweep whose rank is killed resumes with another rank count to those bytes. Label "mpi"; each
// case passes with a message in a build without MPI (CSRO_MPIEXEC is then "").
#include <chrono>
#include <cstdio>
#include <fcntl.h>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <set>
#include <signal.h>
#include <sstream>
#include <string>
#include <sys/wait.h>
#include <thread>
#include <unistd.h>
#include <utility>
#include <vector>

#include <doctest/doctest.h>
#include <nlohmann/json.hpp>

#include "tests/support/cli_run.hpp"

namespace fs = std::filesystem;
using csro::test::fingerprint;
using csro::test::Outcome;
using csro::test::quote;
using csro::test::run;
using csro::test::scratch;

namespace {

const std::string kMpiexec = CSRO_MPIEXEC;
const std::string kConfig = std::string(CSRO_SOURCE_DIR) + "/configs/point_robot.toml";

// The golden point-robot run's sizes with 6 tasks (4 train, 2 test): a run lasts about a second.
const std::vector<std::string> kTiny = {"env.n_tasks=6",
                                        "env.n_train_tasks=4",
                                        "env.n_eval_tasks=2",
                                        "collect.hidden_size=256",
                                        "collect.batch_size=4",
                                        "collect.total_steps=110",
                                        "collect.seed_steps=100",
                                        "collect.eval_every=100",
                                        "collect.det_eval_episodes=1",
                                        "collect.sample_eval_episodes=1",
                                        "data.n_trj=1",
                                        "data.train_epoch=[100, 110, 100]",
                                        "data.eval_epoch=[100, 110, 100]",
                                        "algo.meta_batch=2",
                                        "algo.embedding_batch_size=8",
                                        "algo.batch_size=4",
                                        "algo.num_iterations=3",
                                        "algo.num_train_steps_per_itr=1",
                                        "algo.num_steps_per_eval=40",
                                        "algo.num_evals=1",
                                        "util.checkpoint_every=1"};

// `csro <what> CONFIG --out DIR --threads 1 <tiny sets> <extra>`, under mpirun -np `ranks` (0:
// none)
std::string command(int ranks, const std::string& what, const fs::path& out,
                    const std::string& extra = "") {
  std::string cmd;
  if (ranks > 0)
    cmd = kMpiexec + " --oversubscribe --allow-run-as-root --bind-to none -np " +
          std::to_string(ranks) + " ";
  cmd += csro::test::kCsroBinary + " " + what + " " + quote(kConfig) + " --out " +
         quote(out.string()) + " --threads 1";
  for (const std::string& s : kTiny) cmd += " --set " + quote(s);
  return cmd + (extra.empty() ? "" : " " + extra);
}

// fingerprint() of a directory without the files that differ on purpose between a job of ranks
// and one process (the assignment log; sweep.csv carries wall times), plus every results.json
// without its wall times
std::vector<std::pair<std::string, std::string>> bytes_of(const fs::path& dir) {
  std::vector<std::pair<std::string, std::string>> out;
  for (auto& [rel, digest] : fingerprint(dir)) {
    const std::string name = fs::path(rel).filename().string();
    if (name != "mpi_assignment.csv" && rel != "sweep.csv") out.emplace_back(rel, digest);
  }
  for (const auto& e : fs::recursive_directory_iterator(dir))
    if (e.path().filename() == "results.json") {
      std::ifstream in(e.path());
      nlohmann::json r = nlohmann::json::parse(in);
      r.erase("wall_seconds");
      r.erase("stage_seconds");
      out.emplace_back(fs::relative(e.path(), dir).string(), r.dump());
    }
  std::sort(out.begin(), out.end());
  return out;
}

// Each unit of the log exactly once; returns how many ranks ran some.
std::size_t check_assignment(const fs::path& csv, std::size_t units) {
  std::ifstream in(csv);
  REQUIRE(in);
  std::string line;
  std::getline(in, line);
  CHECK(line == "unit,name,rank,handed_out_s,finished_s");
  std::set<std::size_t> seen;
  std::set<int> ranks;
  while (std::getline(in, line)) {
    std::size_t unit = 0;
    CHECK(std::sscanf(line.c_str(), "%zu,", &unit) == 1);
    CHECK(seen.insert(unit).second);
    ranks.insert(std::stoi(line.substr(line.find(',', line.find(',') + 1) + 1)));
  }
  CHECK(seen.size() == units);
  return ranks.size();
}

bool skip_without_mpi() {
  if (!kMpiexec.empty()) return false;
  MESSAGE("this build has no MPI (CSRO_WITH_MPI): skipped");
  return true;
}

// A command started in the background (its output to `log`); wait() gives its exit code.
struct Background {
  pid_t pid = -1;
  Background(const std::string& cmd, const fs::path& log) {
    pid = ::fork();
    REQUIRE(pid >= 0);
    if (pid == 0) {
      ::setpgid(0, 0);
      const std::string line = cmd + " > " + quote(log.string()) + " 2>&1";
      ::execl("/bin/sh", "sh", "-c", line.c_str(), static_cast<char*>(nullptr));
      ::_exit(127);
    }
  }
  int wait() const {
    int status = 0;
    ::waitpid(pid, &status, 0);
    return WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
  }
};

std::string read_file(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

}  // namespace

TEST_SUITE("mpi") {
  TEST_CASE("mpi collect and run: 1 - 2 and 3 ranks write the bytes of one process") {
    if (skip_without_mpi()) return;
    const fs::path ref = scratch("mpi-collect-ref");
    const Outcome one = run(command(0, "collect", ref));
    INFO(one.output);
    REQUIRE(one.exit_code == 0);
    const auto expected = bytes_of(ref);
    CHECK(expected.size() > 10);  // 6 datasets, 6 task logs, checkpoints, collect.csv, config.toml
    for (int ranks : {1, 2, 3}) {
      CAPTURE(ranks);
      const fs::path dir = scratch("mpi-collect-" + std::to_string(ranks));
      const Outcome o = run(command(ranks, "collect", dir));
      INFO(o.output);
      REQUIRE(o.exit_code == 0);
      CHECK(bytes_of(dir) == expected);
      // one summary line, from rank 0
      CHECK(o.output.find("collect: 6 tasks collected") != std::string::npos);
      CHECK(o.output.find("collect: 6 tasks collected") ==
            o.output.rfind("collect: 6 tasks collected"));
      if (ranks > 1)
        check_assignment(dir / "mpi_assignment.csv", 6);
      else
        CHECK_FALSE(fs::exists(dir / "mpi_assignment.csv"));
    }

    // a whole run: the collection spread over 2 ranks, rank 0 trains
    const fs::path run_ref = scratch("mpi-run-ref"), run_two = scratch("mpi-run-2");
    const Outcome r1 = run(command(0, "run", run_ref));
    INFO(r1.output);
    REQUIRE(r1.exit_code == 0);
    const Outcome r2 = run(command(2, "run", run_two));
    INFO(r2.output);
    REQUIRE(r2.exit_code == 0);
    CHECK(bytes_of(run_two) == bytes_of(run_ref));
    CHECK(fs::exists(run_two / "progress.csv"));
  }

  TEST_CASE("mpi sweep: 1 - 2 and 3 ranks give the bytes of one process - bad input is one error") {
    if (skip_without_mpi()) return;
    const std::string grid = "--seeds 0-1 --algos csro,focal";
    const fs::path ref = scratch("mpi-sweep-ref");
    const Outcome one = run(command(0, "sweep", ref, grid));
    INFO(one.output);
    REQUIRE(one.exit_code == 0);
    const auto expected = bytes_of(ref);
    for (int ranks : {1, 2, 3}) {
      CAPTURE(ranks);
      const fs::path dir = scratch("mpi-sweep-" + std::to_string(ranks));
      const Outcome o = run(command(ranks, "sweep", dir, grid));
      INFO(o.output);
      REQUIRE(o.exit_code == 0);
      CHECK(bytes_of(dir) == expected);
      CHECK(o.output.find("final test return over 2 seeds") !=
            std::string::npos);  // rank 0's table
      CHECK(o.output.find("final test return") == o.output.rfind("final test return"));
      if (ranks > 1) check_assignment(dir / "mpi_assignment.csv", 4);
    }

    // bad input: every rank finds it, one prints it, the job exits 2
    const Outcome bad = run(command(3, "sweep", scratch("mpi-sweep-bad"), "--seeds 3-1"));
    INFO(bad.output);
    CHECK(bad.exit_code == 2);
    CHECK(bad.output.find("--seeds") != std::string::npos);
    CHECK(bad.output.find("error:") == bad.output.rfind("error:"));
  }

  TEST_CASE(
      "mpi sweep: a rank killed mid-sweep loses nothing finished - 3 ranks resume to the bytes of "
      "one process" *
      doctest::test_suite("slow")) {
    if (skip_without_mpi()) return;
    // longer runs (2 s each) than the cases above, so that one is surely in flight when killed
    const std::string grid = "--seeds 0-2 --algos csro,focal --set algo.num_iterations=30";
    const fs::path ref = scratch("mpi-kill-ref"), dir = scratch("mpi-kill");
    const Outcome one = run(command(0, "sweep", ref, grid));
    INFO(one.output);
    REQUIRE(one.exit_code == 0);

    // 2 ranks; once a run has finished, SIGKILL the rank that holds an unfinished run's lock
    fs::create_directories(dir);
    const Background job(command(2, "sweep", dir, grid), dir.parent_path() / "mpi-kill.log");
    pid_t victim = -1;
    fs::path victim_dir;
    std::size_t finished_before = 0;
    const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(120);
    while (victim < 0 && std::chrono::steady_clock::now() < deadline) {
      std::this_thread::sleep_for(std::chrono::milliseconds(5));
      std::error_code ec;
      std::size_t finished = 0;
      std::vector<std::pair<pid_t, fs::path>> holders;
      for (const auto& e : fs::directory_iterator(dir, ec)) {
        if (!e.is_directory() || e.path().filename() == "collect") continue;
        if (fs::exists(e.path() / "results.json")) {
          ++finished;
          continue;
        }
        long pid = 0;
        if (std::sscanf(read_file(e.path() / "csro.lock").c_str(), "pid %ld:", &pid) == 1 &&
            pid != 0 && ::kill(static_cast<pid_t>(pid), 0) == 0)
          holders.emplace_back(static_cast<pid_t>(pid), e.path());
      }
      if (finished > 0 && !holders.empty()) {
        victim = holders.front().first;
        victim_dir = holders.front().second;
        finished_before = finished;
      }
    }
    REQUIRE(victim > 0);
    ::kill(victim, SIGKILL);
    const int rc = job.wait();
    INFO(read_file(dir.parent_path() / "mpi-kill.log"));
    CHECK(rc != 0);
    CHECK_FALSE(fs::exists(victim_dir / "results.json"));
    CHECK_FALSE(fs::exists(dir / "sweep.csv"));

    // resumed with another rank count: the finished runs are kept, the rest done, the same bytes
    const Outcome again = run(command(3, "sweep", dir, grid));
    INFO(again.output);
    REQUIRE(again.exit_code == 0);
    CHECK(again.output.find("finished before; nothing to do") != std::string::npos);
    CHECK(finished_before < 6);
    CHECK(bytes_of(dir) == bytes_of(ref));
  }
}

TEST_SUITE("integration") {
  TEST_CASE("a build without MPI started by mpirun refuses to run instead of running N copies") {
    if (!kMpiexec.empty()) {
      MESSAGE("this build has MPI: the case is for builds without it (CI's ASan build)");
      return;
    }
    // what mpirun puts in every rank's environment
    const Outcome o = run("OMPI_COMM_WORLD_SIZE=2 OMPI_COMM_WORLD_RANK=1 " +
                          csro::test::kCsroBinary + " kernels");
    CHECK(o.exit_code == 2);
    CHECK(o.output.find("built without MPI") != std::string::npos);
    CHECK(run(csro::test::kCsroBinary + " kernels").exit_code == 0);
  }
}
