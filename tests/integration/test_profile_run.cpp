// The profiling counters end to end (engine/core/profile.hpp): a tiny point-robot `csro run`
// writes profile.json, which `csro report` reads and shows; the work counters are the same calls
// on 1 and 2 threads; and with CSRO_PROFILE=0 the run has the same pinned bytes (the counters
// never reach them) and a profile.json that says the counters were off.
#include <filesystem>
#include <map>
#include <string>

#include <doctest/doctest.h>

#include "engine/report/run_data.hpp"
#include "tests/support/cli_run.hpp"
#include "tests/support/temp_dir.hpp"
#include "tests/support/tiny_point_run.hpp"

namespace fs = std::filesystem;

namespace {

using csro::test::fingerprint;
using csro::test::Outcome;
using csro::test::quote;
using csro::test::scratch;

const std::string kBinary = csro::test::kCsroBinary;
const std::string kConfig = std::string(CSRO_SOURCE_DIR) + "/configs/point_robot.toml";

std::string command(const fs::path& out, int threads, const std::string& env = "") {
  std::string cmd = env + " " + kBinary + " run " + quote(kConfig) + " --out " +
                    quote(out.string()) + " --threads " + std::to_string(threads);
  for (const auto& s : csro::test::kTinyPointRobot) cmd += " --set " + quote(s);
  return cmd;
}

csro::report::RunProfile profile_of(const fs::path& dir) {
  const fs::path f = dir / "profile.json";
  REQUIRE(fs::exists(f));
  return csro::report::parse_profile_json(csro::test::read_bytes(f), f.string());
}

std::map<std::string, std::int64_t> calls_of(const csro::report::RunProfile& p) {
  std::map<std::string, std::int64_t> out;
  for (const auto& c : p.counters) out[c.name] = c.calls;
  return out;
}

}  // namespace

TEST_SUITE("integration") {
  // slow (tests/CMakeLists.txt): three whole runs; under ASan every run's profile.json is still
  // written by the end-to-end test's runs
  TEST_CASE("profile: a tiny run writes profile.json, csro report shows it, the bytes stay" *
            doctest::test_suite("slow")) {
    const fs::path two = scratch("profile-t2"), one = scratch("profile-t1"),
                   off = scratch("profile-off");
    for (const auto& [dir, threads, env] :
         {std::tuple{two, 2, std::string()}, std::tuple{one, 1, std::string()},
          std::tuple{off, 2, std::string("CSRO_PROFILE=0")}}) {
      const Outcome o = csro::test::run(command(dir, threads, env));
      INFO(o.output);
      REQUIRE(o.exit_code == 0);
    }

    const csro::report::RunProfile p2 = profile_of(two), p1 = profile_of(one);
    CHECK(p2.enabled);
    CHECK(p2.threads == 2);
    CHECK(p1.threads == 1);
    CHECK(p2.wall_seconds > 0);
    auto c2 = calls_of(p2), c1 = calls_of(p1);
    // the stages: one collection, one load, 3 iterations each trained, evaluated, checkpointed
    CHECK(c2["stage.collect"] == 1);
    CHECK(c2["stage.load"] == 1);
    CHECK(c2["stage.train"] == 3);
    CHECK(c2["stage.eval"] == 3);
    CHECK(c2["stage.checkpoint"] == 3);
    for (const char* work : {"env.step", "kernel.gemm_forward", "kernel.gemm_backward_data",
                             "kernel.gemm_backward_weights", "kernel.act_bias_backward",
                             "kernel.adam", "kernel.loss", "kernel.math"}) {
      CAPTURE(work);
      CHECK(c2[work] > 0);
      CHECK(c2[work] == c1[work]);  // the same work, split by output, whatever the threads
    }
    CHECK(c1["pool.barrier_wait"] == 0);  // one thread: every parallel_for runs inline
    CHECK(c2["pool.barrier_wait"] > 0);
    CHECK(c2["pool.barrier_wait"] == c2["pool.parallel_for"]);
    for (const auto& c : p2.counters) {
      CAPTURE(c.name);
      CHECK(c.seconds >= 0);
      if (c.name.rfind("stage.", 0) == 0) CHECK(c.share <= 1.0 + 1e-9);
    }

    // CSRO_PROFILE=0: counters off, and the same bytes as the profiled runs (profile.json is
    // left out of the fingerprint, as timing.csv is)
    const csro::report::RunProfile p0 = profile_of(off);
    CHECK_FALSE(p0.enabled);
    CHECK(p0.counters.empty());
    const auto f2 = fingerprint(two);
    CHECK(f2.size() > 12);
    CHECK(fingerprint(off) == f2);
    CHECK(fingerprint(one) == f2);
    // results.json does not list profile.json among the files it vouches for
    CHECK(csro::test::read_bytes(two / "results.json").find("profile.json") == std::string::npos);

    // csro report: the profile table and its figure
    const fs::path rep = scratch("profile-report");
    const Outcome r = csro::test::run(kBinary + " report " + quote(two.string()) + " --out " +
                                      quote(rep.string()));
    INFO(r.output);
    REQUIRE(r.exit_code == 0);
    const std::string md = csro::test::read_bytes(rep / "report.md");
    CHECK(md.find("### Profile") != std::string::npos);
    CHECK(md.find("| stage.train | 3 |") != std::string::npos);
    CHECK(fs::file_size(rep / "point_robot_profile.png") > 100);
    const Outcome r0 = csro::test::run(kBinary + " report " + quote(off.string()) + " --out " +
                                       quote(rep.string()));
    INFO(r0.output);
    REQUIRE(r0.exit_code == 0);
    const std::string md0 = csro::test::read_bytes(rep / "report.md");
    CHECK(md0.find("No run of this env has profiling counters") != std::string::npos);
  }

  TEST_CASE("profile: a bad CSRO_PROFILE stops the run before anything is written") {
    const fs::path dir = scratch("profile-bad");
    const Outcome o = csro::test::run(command(dir, 1, "CSRO_PROFILE=yes"));
    INFO(o.output);
    CHECK(o.exit_code == 2);
    CHECK(o.output.find("CSRO_PROFILE") != std::string::npos);
    CHECK_FALSE(fs::exists(dir / "config.toml"));
  }
}
