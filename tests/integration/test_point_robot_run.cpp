// End to end through the csro binary on a tiny point-robot config: the pipeline runs, is
// deterministic (same seed twice, 1 vs 2 threads), resumes to the same bytes after a kill, and
// refuses bad inputs with one clear error.
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <signal.h>
#include <string>
#include <sys/wait.h>
#include <thread>
#include <unistd.h>
#include <vector>

#include <doctest/doctest.h>
#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include "engine/data/hash.hpp"
#include "engine/eval/latent_probe.hpp"
#include "tests/support/cli_run.hpp"
#include "tests/support/tiny_point_run.hpp"

namespace fs = std::filesystem;

namespace {

const std::string kBinary = csro::test::kCsroBinary;
const std::string kConfig = std::string(CSRO_SOURCE_DIR) + "/configs/point_robot.toml";

// A few hundred steps of everything (tests/support/tiny_point_run.hpp): 12 tasks (9 train, test
// tasks 2 6 10), SAC agents of 300 steps, 3 meta-training iterations of 4 steps.
const std::vector<std::string>& kTiny = csro::test::kTinyPointRobot;

using csro::test::fingerprint;
using csro::test::Outcome;
using csro::test::quote;
using csro::test::run;
using csro::test::scratch;

std::string command(const fs::path& out, int threads, const std::vector<std::string>& extra) {
  std::string cmd = kBinary + " run " + quote(kConfig) + " --out " + quote(out.string()) +
                    " --threads " + std::to_string(threads);
  for (const auto& s : kTiny) cmd += " --set " + quote(s);
  for (const auto& s : extra) cmd += " " + s;
  return cmd;
}

// Starts `cmd` in a shell and SIGKILLs it after delay_ms (or reaps it if it finished before).
void kill_after(const std::string& cmd, int delay_ms) {
  const pid_t pid = ::fork();
  REQUIRE(pid >= 0);
  if (pid == 0) {
    ::execl("/bin/sh", "sh", "-c", ("exec " + cmd + " >/dev/null 2>&1").c_str(),
            static_cast<char*>(nullptr));
    ::_exit(127);
  }
  std::this_thread::sleep_for(std::chrono::milliseconds(delay_ms));
  ::kill(pid, SIGKILL);
  int status = 0;
  ::waitpid(pid, &status, 0);
}

}  // namespace

TEST_SUITE("integration") {
  TEST_CASE("point robot run: end to end - deterministic across runs and thread counts") {
    const fs::path a = scratch("a"), b = scratch("b");
    const Outcome ra = run(command(a, 2, {}));
    INFO(ra.output);
    REQUIRE(ra.exit_code == 0);
    CHECK(fs::exists(a / "results.json"));
    CHECK(fs::exists(a / "progress.csv"));
    CHECK(fs::exists(a / "eval.jsonl"));
    CHECK(fs::exists(a / "config.toml"));
    CHECK(fs::exists(a / "checkpoints" / "latest.ckpt"));
    CHECK(fs::exists(a / "datasets" / "task_00.h5"));
    CHECK(ra.output.find("np_online") != std::string::npos);  // the results table
    std::ifstream progress(a / "progress.csv");
    std::string header;
    std::getline(progress, header);
    CHECK(header.find("Average_NpOnlineReturn_all_test_tasks") != std::string::npos);
    CHECK(header.find("Average_OfflineReturn_all_test_tasks") != std::string::npos);
    CHECK(header.find("Average_OnlineReturn_all_test_tasks") != std::string::npos);
    // the latent probe: per test task (2 6 10) one line from all its offline data, then one per
    // kept label (100, 200), each with kProbeDraws z's of the latent size
    std::ifstream latents(a / "latents.jsonl");
    std::vector<nlohmann::json> lines;
    for (std::string line; std::getline(latents, line);)
      lines.push_back(nlohmann::json::parse(line));
    REQUIRE(lines.size() == 9);
    for (std::size_t i = 0; i < lines.size(); ++i) {
      CAPTURE(i);
      CHECK(lines[i]["task"] == std::vector<int>{2, 6, 10}[i / 3]);
      CHECK(lines[i]["source"] == (i % 3 == 0 ? "offline" : "label"));
      if (i % 3 != 0) CHECK(lines[i]["label"] == static_cast<int>(100 * (i % 3)));
      CHECK(lines[i]["z"].size() == csro::eval::kProbeDraws);
      CHECK(lines[i]["z"][0].size() == 20);
    }

    const Outcome rb = run(command(b, 1, {}));
    INFO(rb.output);
    REQUIRE(rb.exit_code == 0);
    const auto fa = fingerprint(a), fb = fingerprint(b);
    CHECK(fa.size() > 12);
    CHECK(fa == fb);

    // re-running a finished directory does nothing new and changes nothing, results.json (with
    // the first run's wall times) included, and still prints the table
    auto read = [](const fs::path& f) {
      std::ifstream in(f, std::ios::binary);
      return std::string(std::istreambuf_iterator<char>(in), {});
    };
    const std::string results_before = read(a / "results.json");
    const Outcome again = run(command(a, 2, {}));
    INFO(again.output);
    REQUIRE(again.exit_code == 0);
    CHECK(fingerprint(a) == fa);
    CHECK(read(a / "results.json") == results_before);
    CHECK(again.output.find("finished before") != std::string::npos);
    CHECK(again.output.find("np_online") != std::string::npos);
  }

  TEST_CASE("point robot run: killed at any moment and resumed gives the same bytes" *
            doctest::test_suite("slow")) {
    const fs::path ref = scratch("ref");
    REQUIRE(run(command(ref, 2, {})).exit_code == 0);
    const auto expected = fingerprint(ref);
    for (int delay_ms : {150, 700, 1500}) {
      CAPTURE(delay_ms);
      const fs::path dir = scratch("kill" + std::to_string(delay_ms));
      kill_after(command(dir, 2, {}), delay_ms);
      const Outcome resumed = run(command(dir, 2, {}));
      INFO(resumed.output);
      REQUIRE(resumed.exit_code == 0);
      CHECK(fingerprint(dir) == expected);
    }
  }

  TEST_CASE("point robot run: corro killed in any stage and resumed gives the same bytes" *
            doctest::test_suite("slow")) {
    // long enough stages that the kills land in collection, the CVAE, InfoNCE or training
    const std::vector<std::string> corro = {
        "--set algo.name=corro",       "--set corro.cvae_batch=32",  "--set corro.nce_batch=8",
        "--set corro.nce_negatives=4", "--set corro.cvae_epochs=30", "--set corro.nce_updates=300"};
    const fs::path ref = scratch("corro_ref");
    const Outcome r = run(command(ref, 2, corro));
    INFO(r.output);
    REQUIRE(r.exit_code == 0);
    CHECK(fs::exists(ref / "stages.csv"));
    const auto expected = fingerprint(ref);
    for (int delay_ms : {600, 1200, 2000}) {
      CAPTURE(delay_ms);
      const fs::path dir = scratch("corro_kill" + std::to_string(delay_ms));
      kill_after(command(dir, 2, corro), delay_ms);
      const Outcome resumed = run(command(dir, 2, corro));
      INFO(resumed.output);
      REQUIRE(resumed.exit_code == 0);
      CHECK(fingerprint(dir) == expected);
    }
  }

  TEST_CASE("point robot run: bad inputs give one clear error and exit non-zero") {
    // Made once: doctest re-enters this test case from the top for every SUBCASE (7 whole runs
    // before, 4.5 minutes under ASan), and no subcase changes it (they change copies).
    static const fs::path good = [] {
      const fs::path d = scratch("good");
      REQUIRE(run(command(d, 2, {})).exit_code == 0);
      return d;
    }();

    auto copy_run = [&](const std::string& name) {
      const fs::path d = scratch(name);
      fs::copy(good, d, fs::copy_options::recursive);
      fs::remove(d / "checkpoints" / "latest.ckpt");  // force training (and dataset loading) again
      fs::remove(d / "results.json");
      return d;
    };

    SUBCASE("truncated dataset") {
      const fs::path d = copy_run("trunc");
      const fs::path f = d / "datasets" / "task_00.h5";
      fs::resize_file(f, fs::file_size(f) / 2);
      const Outcome o = run(command(d, 2, {}));
      CHECK(o.exit_code != 0);
      CHECK(o.output.find("task_00.h5") != std::string::npos);
    }
    SUBCASE("corrupt checkpoint") {
      const fs::path d = scratch("corrupt");
      fs::copy(good, d, fs::copy_options::recursive);
      const fs::path ck = d / "checkpoints" / "latest.ckpt";
      {
        std::fstream io(ck, std::ios::in | std::ios::out | std::ios::binary);
        io.seekp(100);
        io.put('\x5a');
      }
      fs::remove(d / "results.json");
      const auto before = csro::sha256_file(ck);
      const Outcome o = run(command(d, 2, {}));
      CHECK(o.exit_code != 0);
      CHECK(o.output.find("latest.ckpt") != std::string::npos);
      CHECK(o.output.find("corrupt") != std::string::npos);
      CHECK(csro::sha256_file(ck) == before);  // refused, never overwritten
    }
    SUBCASE("unwritable output directory") {
      const fs::path blocker = scratch("blocker");
      { std::ofstream(blocker) << "a file, not a directory"; }
      const Outcome o = run(command(blocker / "sub", 2, {}));
      CHECK(o.exit_code != 0);
      CHECK(o.output.find("blocker") != std::string::npos);
      CHECK(o.output.find("csro: error") != std::string::npos);
    }
    SUBCASE("a finished directory whose results.json is another config's") {
      const fs::path d = scratch("foreign-results");
      fs::copy(good, d, fs::copy_options::recursive);
      std::string text;
      {
        std::ifstream in(d / "results.json");
        text.assign(std::istreambuf_iterator<char>(in), {});
      }
      const std::string field = "\"config_hash\": \"";
      const std::size_t at = text.find(field);
      REQUIRE(at != std::string::npos);
      text.replace(at + field.size(), 16, "0123456789abcdef");
      { std::ofstream(d / "results.json") << text; }
      const Outcome o = run(command(d, 2, {}));
      CHECK(o.exit_code == 2);
      CHECK(o.output.find("results.json") != std::string::npos);
      CHECK(o.output.find("config_hash") != std::string::npos);
      CHECK(o.output.find("finished before") == std::string::npos);
    }
    SUBCASE("a damaged results.json: nested 200000 deep, or a number out of range") {
      for (const std::string& bad :
           {std::string(200000, '['), std::string("{\"np_online\": 1e999}")}) {
        const fs::path d = scratch("damaged-results");
        fs::copy(good, d, fs::copy_options::recursive);
        { std::ofstream(d / "results.json") << bad; }
        const Outcome o = run(command(d, 2, {}));
        CHECK(o.exit_code == 2);  // one clear error, not SIGSEGV (139)
        CHECK(o.output.find("results.json") != std::string::npos);
        CHECK(o.output.find("csro: error") != std::string::npos);
        const Outcome rep = run(kBinary + " report " + quote(d.string()) + " --out " +
                                quote(scratch("damaged-report").string()));
        CHECK(rep.exit_code == 2);
        CHECK(rep.output.find("results.json") != std::string::npos);
      }
    }
    SUBCASE("a config the compiled sizes reject leaves nothing behind") {
      for (const char* bad : {"collect.hidden_size=64", "env.obs_dim=7"}) {
        CAPTURE(bad);
        const fs::path d = scratch("rejected");
        const Outcome o = run(command(d, 2, {"--set", bad}));
        CHECK(o.exit_code == 2);
        CHECK(o.output.find(std::string(bad).substr(0, std::string(bad).find('='))) !=
              std::string::npos);
        CHECK_FALSE(fs::exists(d));  // not even config.toml
      }
    }
    SUBCASE("another config in the same directory") {
      const fs::path d = scratch("other");
      fs::copy(good, d, fs::copy_options::recursive);
      const Outcome o = run(command(d, 2, {"--set", "algo.discount=0.5"}));
      CHECK(o.exit_code == 2);
      CHECK(o.output.find("config.toml") != std::string::npos);
    }
  }
}

TEST_SUITE("integration") {
  TEST_CASE(
      "point robot sweep: shared collection - each run equals the same run alone - resumable" *
      doctest::test_suite("slow")) {
    const fs::path root = scratch("sweep"), alone = scratch("sweep-alone");
    std::string cmd = kBinary + " sweep " + quote(kConfig) +
                      " --seeds 0-1 --algos csro,offpearl --jobs 2" + " --threads 2 --out " +
                      quote(root.string());
    for (const auto& s : kTiny) cmd += " --set " + quote(s);
    const Outcome sw = run(cmd);
    INFO(sw.output);
    REQUIRE(sw.exit_code == 0);
    CHECK(fs::exists(root / "sweep.csv"));
    CHECK(fs::exists(root / "collect" / "datasets" / "task_00.h5"));
    for (const char* pair : {"point_robot-csro-seed0", "point_robot-csro-seed1",
                             "point_robot-offpearl-seed0", "point_robot-offpearl-seed1"}) {
      CAPTURE(pair);
      CHECK(fs::exists(root / pair / "results.json"));
      CHECK_FALSE(fs::exists(root / pair / "datasets"));  // the runs read the shared collection
    }

    // the same (algo, seed) on its own, collecting for itself, with another thread count
    const Outcome one = run(command(alone, 1, {"--seed", "1", "--set", "algo.name=offpearl"}));
    INFO(one.output);
    REQUIRE(one.exit_code == 0);
    const auto in_sweep = fingerprint(root / "point_robot-offpearl-seed1");
    const auto by_itself = fingerprint(alone);
    CHECK(in_sweep.size() > 3);
    for (const auto& [rel, digest] : in_sweep) {
      CAPTURE(rel);
      const auto it = std::find_if(by_itself.begin(), by_itself.end(),
                                   [&](const auto& p) { return p.first == rel; });
      REQUIRE(it != by_itself.end());
      CHECK(it->second == digest);
    }
    CHECK(fingerprint(root / "collect" / "datasets") == fingerprint(alone / "datasets"));

    // a second sweep finds everything done and changes nothing
    const auto before = fingerprint(root / "point_robot-csro-seed0");
    const Outcome again = run(cmd);
    INFO(again.output);
    REQUIRE(again.exit_code == 0);
    CHECK(again.output.find("40 found complete") == std::string::npos);  // 12 tasks, all found
    CHECK(again.output.find("12 found complete") != std::string::npos);
    CHECK(fingerprint(root / "point_robot-csro-seed0") == before);

    const Outcome bad = run(kBinary + " sweep " + quote(kConfig) + " --seeds 3-1");
    CHECK(bad.exit_code == 2);
    CHECK(bad.output.find("--seeds") != std::string::npos);
  }
}
