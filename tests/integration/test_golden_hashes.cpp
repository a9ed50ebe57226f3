// Golden hashes: the bytes of four tiny runs (tests/golden/*.toml) are pinned in
// tests/golden/hashes.txt, so "the same bytes on every machine" is checked against a fixed
// record, not only between two runs on one machine. Natively each run is repeated on every kernel
// variant this CPU has (CSRO_KERNELS); with CSRO_GOLDEN_LAUNCHER set (`.ci/run` sets
// "qemu-x86_64 -cpu max" and "qemu-x86_64 -cpu Nehalem") the binary runs under it once and its
// own dispatch picks the variant; CSRO_GOLDEN_RUNS=a,b limits it to some runs (emulation is slow).
// CSRO_GOLDEN_UPDATE=1 rewrites the record from the ref variant (tests/golden/README.md says when
// that is right).
#include <algorithm>
#include <cctype>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>
#include <string>
#include <vector>

#include <doctest/doctest.h>
#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include "engine/core/atomic_file.hpp"
#include "engine/data/hash.hpp"
#include "kernels/kernels.hpp"
#include "tests/support/cli_run.hpp"

namespace fs = std::filesystem;

namespace {

const fs::path kGoldenDir = fs::path(CSRO_SOURCE_DIR) / "tests" / "golden";
const fs::path kRecord = kGoldenDir / "hashes.txt";

// in order: the offpearl and corro runs reuse the sac run's collection (data.dir)
const std::vector<std::string> kRuns = {"point_robot_sac", "point_robot_offpearl",
                                        "point_robot_corro", "cheetah_vel_brac", "ant_goal_ode"};

// (run, file) -> sha256
using Hashes = std::map<std::pair<std::string, std::string>, std::string>;

std::string env_or_empty(const char* name) {
  const char* v = std::getenv(name);
  return v ? std::string(v) : std::string();
}

// results.json without the fields that hold wall-clock time
std::string results_without_wall_times(const fs::path& file) {
  std::ifstream in(file);
  REQUIRE_MESSAGE(in.good(), "cannot open ", file.string());
  nlohmann::json j = nlohmann::json::parse(in);
  j.erase("wall_seconds");
  j.erase("stage_seconds");
  const std::string text = j.dump(1);
  return csro::sha256_hex(std::as_bytes(std::span(text.data(), text.size())));
}

// What the record pins of one run: its datasets (wherever the collection lives), progress.csv,
// eval.jsonl, latents.jsonl, the final checkpoint and results.json without wall times.
void fingerprint_run(const std::string& run, const fs::path& run_dir, const fs::path& data_dir,
                     Hashes& out) {
  std::vector<fs::path> datasets;
  for (const auto& e : fs::directory_iterator(data_dir / "datasets"))
    if (e.path().extension() == ".h5") datasets.push_back(e.path());
  std::sort(datasets.begin(), datasets.end());
  REQUIRE_FALSE(datasets.empty());
  for (const auto& f : datasets)
    out[{run, "datasets/" + f.filename().string()}] = csro::sha256_file(f);
  for (const char* f : {"progress.csv", "eval.jsonl", "latents.jsonl", "checkpoints/latest.ckpt"})
    out[{run, f}] = csro::sha256_file(run_dir / f);
  out[{run, "results.json (no wall times)"}] = results_without_wall_times(run_dir / "results.json");
}

// CSRO_GOLDEN_RUNS (comma-separated) or every run; a name that is not a golden run is an error
std::vector<std::string> selected_runs() {
  const std::string list = env_or_empty("CSRO_GOLDEN_RUNS");
  if (list.empty()) return kRuns;
  std::vector<std::string> out;
  std::istringstream in(list);
  for (std::string name; std::getline(in, name, ',');) {
    REQUIRE_MESSAGE(std::find(kRuns.begin(), kRuns.end(), name) != kRuns.end(),
                    "CSRO_GOLDEN_RUNS: '", name, "' is not a golden run (tests/golden/*.toml)");
    out.push_back(name);
  }
  // the offpearl and corro runs read the sac run's collection
  for (const char* reader : {"point_robot_offpearl", "point_robot_corro"})
    if (std::find(out.begin(), out.end(), reader) != out.end())
      REQUIRE_MESSAGE(std::find(out.begin(), out.end(), "point_robot_sac") != out.end(),
                      "CSRO_GOLDEN_RUNS: ", reader, " needs point_robot_sac before it");
  return out;
}

Hashes run_all(const std::vector<std::string>& runs, const std::string& launcher,
               const std::string& variant) {
  // one scratch folder per variant or launcher, so two launchers can run side by side
  std::string tag = variant;
  if (variant.empty())
    for (char c : launcher) tag += std::isalnum(static_cast<unsigned char>(c)) ? c : '-';
  const fs::path root = csro::test::scratch("golden-" + tag);
  const fs::path point_data = root / "point_robot_data";
  Hashes hashes;
  for (const std::string& run : runs) {
    const fs::path out = root / run;
    const bool point = run.rfind("point_robot", 0) == 0;
    std::string cmd = variant.empty() ? "" : "CSRO_KERNELS=" + variant + " ";
    if (!launcher.empty()) cmd += launcher + " ";
    // emulated threads only spin against each other; natively 2 threads also check that the
    // record does not depend on the thread count
    cmd += csro::test::kCsroBinary + " run " +
           csro::test::quote((kGoldenDir / (run + ".toml")).string()) + " --out " +
           csro::test::quote(out.string()) + " --threads " + (launcher.empty() ? "2" : "1");
    if (point) cmd += " --set " + csro::test::quote("data.dir=" + point_data.string());
    const csro::test::Outcome r = csro::test::run(cmd);
    INFO(cmd);
    INFO(r.output);
    REQUIRE(r.exit_code == 0);
    fingerprint_run(run, out, point ? point_data : out, hashes);
  }
  return hashes;
}

Hashes read_record() {
  Hashes h;
  std::ifstream in(kRecord);
  REQUIRE_MESSAGE(in.good(), "cannot open ", kRecord.string());
  std::string line;
  while (std::getline(in, line)) {
    if (line.empty() || line[0] == '#') continue;
    // <sha256> <run> <file...>; the file name may hold spaces
    std::istringstream ls(line);
    std::string sha, run;
    ls >> sha >> run;
    std::string file;
    std::getline(ls >> std::ws, file);
    REQUIRE_MESSAGE((sha.size() == 64 && !run.empty() && !file.empty()), kRecord.string(),
                    ": malformed line '", line, "'");
    h[{run, file}] = sha;
  }
  return h;
}

void write_record(const Hashes& h) {
  std::string text =
      "# sha256 <run> <file>: the bytes of the golden runs (tests/golden/README.md).\n"
      "# Written by CSRO_GOLDEN_UPDATE=1 build/tests/csro_tests -ts=golden\n";
  for (const auto& [key, sha] : h) text += fmt::format("{} {} {}\n", sha, key.first, key.second);
  csro::write_file_atomic(kRecord, text);
}

// every recorded file of the runs that ran, and nothing else
void check_against_record(const Hashes& actual, const Hashes& record,
                          const std::vector<std::string>& runs, const std::string& where) {
  std::size_t expected = 0;
  for (const auto& [key, sha] : record) {
    if (std::find(runs.begin(), runs.end(), key.first) == runs.end()) continue;
    ++expected;
    const auto it = actual.find(key);
    const std::string got = it == actual.end() ? "(missing)" : it->second;
    CHECK_MESSAGE(got == sha, where, ": ", key.first, " ", key.second, " is ", got, ", recorded ",
                  sha);
  }
  CHECK_MESSAGE(actual.size() == expected, where, ": ", actual.size(),
                " files hashed, the record has ", expected, " for these runs");
}

}  // namespace

TEST_SUITE("golden") {
  TEST_CASE("golden hashes: the tiny runs reproduce tests/golden/hashes.txt") {
    const std::string launcher = env_or_empty("CSRO_GOLDEN_LAUNCHER");
    if (env_or_empty("CSRO_GOLDEN_UPDATE") == "1") {
      REQUIRE_MESSAGE(launcher.empty(), "CSRO_GOLDEN_UPDATE records from the native ref variant");
      REQUIRE_MESSAGE(env_or_empty("CSRO_GOLDEN_RUNS").empty(),
                      "CSRO_GOLDEN_UPDATE records every run");
      write_record(run_all(kRuns, "", "ref"));
      MESSAGE("rewrote ", kRecord.string());
    }
    const Hashes record = read_record();
    REQUIRE(record.size() >= 4 * kRuns.size());
    const std::vector<std::string> runs = selected_runs();
    if (!launcher.empty()) {
      check_against_record(run_all(runs, launcher, ""), record, runs, launcher);
      return;
    }
    for (auto v : {csro::kernels::Variant::ref, csro::kernels::Variant::avx2,
                   csro::kernels::Variant::avx512}) {
      const std::string name(csro::kernels::name(v));
      if (!csro::kernels::available(v)) {
        MESSAGE("kernel variant ", name, " is not available here: not checked");
        continue;
      }
      CAPTURE(name);
      check_against_record(run_all(runs, "", name), record, runs, "CSRO_KERNELS=" + name);
    }
  }
}
