// `csro sweep --grid` on the tiny point robot: each grid point's run has the bytes of the same
// `csro run --set KEY=V` alone, the grid's keys and values name the run directories and fill
// sweep.csv's columns, a second sweep finds everything done, several --grid make their cartesian
// product, and bad grids are one error (exit 2) before anything is written.
#include <algorithm>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>
#include <vector>

#include <doctest/doctest.h>
#include <nlohmann/json.hpp>

#include "engine/data/hash.hpp"
#include "tests/support/cli_run.hpp"
#include "tests/support/tiny_point_run.hpp"

namespace fs = std::filesystem;

namespace {

using csro::test::fingerprint;
using csro::test::Outcome;
using csro::test::quote;
using csro::test::run;
using csro::test::scratch;

const std::string kBinary = csro::test::kCsroBinary;
const std::string kConfig = std::string(CSRO_SOURCE_DIR) + "/configs/point_robot.toml";

std::string tiny_sets() {
  std::string out;
  for (const auto& s : csro::test::kTinyPointRobot) out += " --set " + quote(s);
  return out;
}

std::string sweep_command(const fs::path& root, const std::string& grid) {
  return kBinary + " sweep " + quote(kConfig) + " --seeds 0 --algos csro " + grid +
         " --threads 2 --out " + quote(root.string()) + tiny_sets();
}

std::string slurp(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

// results.json without the wall times, the only bytes of it that differ between equal runs
std::string results_without_wall_times(const fs::path& file) {
  nlohmann::json j = nlohmann::json::parse(slurp(file));
  j.erase("wall_seconds");
  j.erase("stage_seconds");
  return j.dump();
}

// every file of the sweep's run (checkpoint, progress.csv, eval.jsonl, config.toml's hash line,
// ...) equals the run made alone, and so do their results.json but the wall times
void check_same_run(const fs::path& in_sweep, const fs::path& alone) {
  const auto a = fingerprint(in_sweep), b = fingerprint(alone);
  CHECK(a.size() > 3);
  for (const auto& [rel, digest] : a) {
    CAPTURE(rel);
    const auto it = std::find_if(b.begin(), b.end(), [&](const auto& p) { return p.first == rel; });
    REQUIRE(it != b.end());
    CHECK(it->second == digest);
  }
  CHECK(results_without_wall_times(in_sweep / "results.json") ==
        results_without_wall_times(alone / "results.json"));
}

}  // namespace

TEST_SUITE("integration") {
  TEST_CASE(
      "sweep --grid: each grid point equals the same run alone, names its directory and "
      "columns, resumes, and makes a cartesian product" *
      doctest::test_suite("slow")) {
    const fs::path root = scratch("grid-sweep");
    const std::string grid = "--grid algo.club_loss_weight=5,100";
    const Outcome sw = run(sweep_command(root, grid));
    INFO(sw.output);
    REQUIRE(sw.exit_code == 0);
    const fs::path w5 = root / "point_robot-csro-club_loss_weight=5.0-seed0";
    const fs::path w100 = root / "point_robot-csro-club_loss_weight=100.0-seed0";
    REQUIRE(fs::exists(w5 / "results.json"));
    REQUIRE(fs::exists(w100 / "results.json"));
    CHECK(slurp(w5 / "config.toml").find("club_loss_weight = 5.0\n") != std::string::npos);
    // the value reached the learner: the two checkpoints differ
    CHECK(csro::sha256_file(w5 / "checkpoints" / "latest.ckpt") !=
          csro::sha256_file(w100 / "checkpoints" / "latest.ckpt"));

    // sweep.csv: the grid key's column between algo and seed; the table groups by grid point
    const std::string csv = slurp(root / "sweep.csv");
    CHECK(csv.rfind("algo,algo.club_loss_weight,seed,np_online,offline,prior,wall_seconds\n", 0) ==
          0);
    CHECK(csv.find("\ncsro,5.0,0,") != std::string::npos);
    CHECK(csv.find("\ncsro,100.0,0,") != std::string::npos);
    CHECK(sw.output.find("club_loss_weight") != std::string::npos);
    CHECK(sw.output.find("1 grid points") == std::string::npos);
    CHECK(sw.output.find("2 grid points x 1 seeds") != std::string::npos);

    // each equals `csro run --seed 0 --set algo.name=csro --set KEY=V` alone (another thread
    // count; the second reads the first one's collection through data.dir, outside the hash)
    const fs::path alone5 = scratch("grid-alone-5"), alone100 = scratch("grid-alone-100");
    const std::string alone = kBinary + " run " + quote(kConfig) + tiny_sets() +
                              " --threads 1 --seed 0 --set algo.name=csro";
    const Outcome a5 =
        run(alone + " --set algo.club_loss_weight=5 --out " + quote(alone5.string()));
    INFO(a5.output);
    REQUIRE(a5.exit_code == 0);
    const Outcome a100 =
        run(alone + " --set algo.club_loss_weight=100 --set " +
            quote("data.dir=" + alone5.string()) + " --out " + quote(alone100.string()));
    INFO(a100.output);
    REQUIRE(a100.exit_code == 0);
    check_same_run(w5, alone5);
    check_same_run(w100, alone100);
    CHECK(fingerprint(root / "collect" / "datasets") == fingerprint(alone5 / "datasets"));

    // a second sweep finds the collection and both runs complete and rewrites nothing
    const auto before5 = fingerprint(w5), before100 = fingerprint(w100);
    const std::string results5 = slurp(w5 / "results.json");
    const Outcome again = run(sweep_command(root, grid));
    INFO(again.output);
    REQUIRE(again.exit_code == 0);
    CHECK(again.output.find("0 tasks collected, 12 found complete") != std::string::npos);
    CHECK(fingerprint(w5) == before5);
    CHECK(fingerprint(w100) == before100);
    CHECK(slurp(w5 / "results.json") == results5);  // wall times included: not run again
    CHECK(slurp(root / "sweep.csv") == csv);

    // two --grid: their cartesian product, the first --grid slowest. club_negatives = "task" is
    // its default, outside the hash, so that point is the weight-5 run above under a longer name
    const Outcome product =
        run(sweep_command(root, grid + " --grid algo.club_negatives=task,batch"));
    INFO(product.output);
    REQUIRE(product.exit_code == 0);
    const char* const names[] = {"club_loss_weight=5.0-club_negatives=task",
                                 "club_loss_weight=5.0-club_negatives=batch",
                                 "club_loss_weight=100.0-club_negatives=task",
                                 "club_loss_weight=100.0-club_negatives=batch"};
    for (const char* name : names) {
      CAPTURE(name);
      CHECK(
          fs::exists(root / ("point_robot-csro-" + std::string(name) + "-seed0") / "results.json"));
    }
    const fs::path task5 = root / "point_robot-csro-club_loss_weight=5.0-club_negatives=task-seed0";
    const fs::path batch5 =
        root / "point_robot-csro-club_loss_weight=5.0-club_negatives=batch-seed0";
    CHECK(csro::sha256_file(task5 / "checkpoints" / "latest.ckpt") ==
          csro::sha256_file(w5 / "checkpoints" / "latest.ckpt"));
    CHECK(csro::sha256_file(batch5 / "checkpoints" / "latest.ckpt") !=
          csro::sha256_file(w5 / "checkpoints" / "latest.ckpt"));
    const std::string csv2 = slurp(root / "sweep.csv");
    CHECK(csv2.rfind("algo,algo.club_loss_weight,algo.club_negatives,seed,", 0) == 0);
    const std::size_t rows[] = {csv2.find("\ncsro,5.0,task,0,"), csv2.find("\ncsro,5.0,batch,0,"),
                                csv2.find("\ncsro,100.0,task,0,"),
                                csv2.find("\ncsro,100.0,batch,0,")};
    for (std::size_t r : rows) CHECK(r != std::string::npos);
    CHECK(std::is_sorted(std::begin(rows), std::end(rows)));
  }

  TEST_CASE("sweep --grid: a bad grid is one line, exit 2, before anything is written") {
    const fs::path root = scratch("grid-sweep-bad");
    struct Case {
      std::string args;
      std::vector<std::string> says;
    };
    const Case cases[] = {
        {"--grid algo.club_los_weight=5,25",
         {"algo.club_los_weight", "did you mean 'algo.club_loss_weight'"}},
        {"--grid algo.club_loss_weight=5,heavy",
         {"algo.club_loss_weight", "from --grid algo.club_loss_weight=heavy", "number >= 0"}},
        {"--grid algo.club_negatives=task,all",
         {"algo.club_negatives", "from --grid algo.club_negatives=all", "\"task\", \"batch\""}},
        {"--grid algo.club_loss_weight=5,25 --set algo.club_loss_weight=10",
         {"algo.club_loss_weight", "both in --set and --grid"}},
        {"--grid algo.club_loss_weight=", {"algo.club_loss_weight", "no values"}},
        {"--grid algo.club_loss_weight=5,,25", {"algo.club_loss_weight", "an empty value"}},
        {"--grid club_loss_weight", {"--grid", "KEY=V1,V2"}},
        {"--grid algo.club_loss_weight=5,5.0", {"a value given twice", "both 5.0"}},
        {"--grid algo.z_loss_weight=1 --grid algo.z_loss_weight=2", {"two --grid options"}},
        {"--grid algo.name=csro,focal", {"--algos"}},
        {"--grid util.seed=1,2", {"--seeds"}},
        {"--grid util.threads=1,2", {"outside the config hash"}},
        {"--grid collect.lr=0.001,0.0001", {"collect.lr", "share one collection"}},
    };
    for (const Case& c : cases) {
      CAPTURE(c.args);
      const Outcome o = run(kBinary + " sweep " + quote(kConfig) + " --seeds 0 --algos csro " +
                            c.args + " --out " + quote(root.string()));
      CHECK(o.exit_code == 2);
      CHECK(o.output.rfind("csro: error: ", 0) == 0);
      CHECK(std::count(o.output.begin(), o.output.end(), '\n') == 1);
      for (const std::string& part : c.says) {
        CAPTURE(part);
        CHECK(o.output.find(part) != std::string::npos);
      }
      CHECK_FALSE(fs::exists(root));
    }
  }
}
