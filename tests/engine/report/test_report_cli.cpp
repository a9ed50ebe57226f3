// `csro report` end to end through the built binary on a fake sweep of 2 algos x 2 seeds with
// known numbers: report.md has the right means, spreads and gaps, every figure is a PNG, and
// bad input or a missing gnuplot fail with one clear message and no report.
#include <cstdio>
#include <filesystem>
#include <string>
#include <sys/wait.h>

#include <doctest/doctest.h>
#include <fmt/format.h>

#include "tests/engine/report/fake_run.hpp"
#include "tests/support/cli_run.hpp"
#include "tests/support/temp_dir.hpp"

namespace fs = std::filesystem;

namespace {

const std::string kBinary = csro::test::kCsroBinary;
using csro::test::Outcome;

// built by appends: `"'" + temporary` trips a GCC 12 -Wrestrict false positive
std::string q(const fs::path& p) {
  std::string s = "'";
  s += p.string();
  s += "'";
  return s;
}

Outcome run(const std::string& args, const std::string& env = "") {
  return csro::test::run(env + " " + kBinary + " " + args);
}

bool contains(const std::string& text, const std::string& part) {
  return text.find(part) != std::string::npos;
}

bool is_png(const fs::path& p) {
  const std::string bytes = csro::test::read_bytes(p);
  return bytes.size() > 100 && bytes.compare(0, 8, "\x89PNG\r\n\x1a\n") == 0;
}

}  // namespace

TEST_SUITE("integration") {
  TEST_CASE("csro report: a fake sweep of 2 algos x 2 seeds end to end") {
    csro::test::TempDir tmp("report-cli");
    const fs::path sweep = tmp / "sweep", out = tmp / "rep";
    csro::test::write_fake_sweep(sweep);

    const Outcome o = run("report " + q(sweep) + " --out " + q(out));
    INFO(o.output);
    REQUIRE(o.exit_code == 0);
    CHECK(contains(o.output, "report of 4 runs with 4 figures"));
    CHECK_FALSE(contains(o.output, "gnuplot said"));  // no warning from any script
    const std::string md = csro::test::read_bytes(out / "report.md");
    INFO(md);
    CHECK(contains(
        md,
        "| csro | 2 | 2 | -11.000 ± 1.414 | -8.500 ± 0.707 | -15.000 ± 0.000 | 2.500 ± 0.707 |"));
    CHECK(contains(
        md,
        "| focal | 2 | 2 | -15.000 ± 1.414 | -9.500 ± 0.707 | -15.000 ± 0.000 | 5.500 ± 0.707 |"));
    for (const char* stem :
         {"point_robot_curves", "point_robot_shift", "point_robot_context", "point_robot_z_pca"}) {
      CAPTURE(stem);
      CHECK(is_png(out / (std::string(stem) + ".png")));
      CHECK(fs::file_size(out / (std::string(stem) + ".gp")) > 0);
      CHECK(fs::file_size(out / (std::string(stem) + ".dat")) > 0);
      CHECK(contains(md, std::string("](") + stem + ".png)"));
    }
    for (const auto& e : fs::directory_iterator(out))
      CHECK_FALSE(contains(e.path().filename().string(), ".tmp"));

    // the default report directory is report/ under the first DIR, and a second report does not
    // take the first one for a run
    for (int i = 0; i < 2; ++i) {
      const Outcome d = run("report " + q(sweep));
      INFO(d.output);
      CHECK(d.exit_code == 0);
      CHECK(contains(d.output, "report of 4 runs"));
    }
    CHECK(is_png(sweep / "report" / "point_robot_curves.png"));
  }

  TEST_CASE("csro report: a grid sweep with its collection and latent probe") {
    csro::test::TempDir tmp("report-grid");
    const fs::path sweep = tmp / "sweep", out = tmp / "rep";
    csro::test::write_collection(sweep / "collect");
    for (int w = 0; w < 2; ++w)
      for (int s = 0; s < 2; ++s) {
        csro::test::FakeRun r;
        r.seed = s;
        r.hash = fmt::format("{:016x}", 0x700 + 16 * w + s);
        r.probe = s == 0;  // seed 1 as made before the probe
        r.toml = csro::test::collection_toml(
            "runs/elsewhere/collect",
            fmt::format("club_loss_weight = {}\n", w == 0 ? "5.0" : "100.0"));
        csro::test::write_fake_run(
            sweep / fmt::format("pr-csro-club_loss_weight={}-seed{}", w == 0 ? 5 : 100, s), r);
      }
    const Outcome o = run("report " + q(sweep) + " --out " + q(out));
    INFO(o.output);
    REQUIRE(o.exit_code == 0);
    CHECK(contains(o.output, "report of 4 runs with 5 figures"));
    CHECK_FALSE(contains(o.output, "gnuplot said"));
    const std::string md = csro::test::read_bytes(out / "report.md");
    INFO(md);
    CHECK(contains(md, "| csro club_loss_weight=5 | 2 | 2 |"));
    CHECK(contains(md, "| csro club_loss_weight=100 | 2 | 2 |"));
    CHECK(contains(md, "### Data"));
    CHECK(contains(md, "### Context shift"));
    CHECK(contains(md, "| csro club_loss_weight=5 | np_online | 2 | 1.000 (n=1) |"));
    CHECK(is_png(out / "point_robot_data.png"));
    const std::string csv = csro::test::read_bytes(out / "meter.csv");
    INFO(csv);
    CHECK(csv.rfind("env,group,algo,seed,protocol,measure,value\n", 0) == 0);
    CHECK(contains(csv, "point_robot,csro club_loss_weight=5,csro,0,np_online,identification,1\n"));
    CHECK(contains(csv, "point_robot,csro club_loss_weight=5,csro,1,np_online,identification,\n"));
    CHECK(
        contains(csv, "point_robot,csro club_loss_weight=100,csro,n,np_online,identification,1\n"));
    CHECK(
        contains(csv, "point_robot,csro club_loss_weight=100,csro,n,np_online,variance_ratio,2\n"));
  }

  TEST_CASE("csro report: without gnuplot one clear error and no report") {
    csro::test::TempDir tmp("report-nognuplot");
    csro::test::write_fake_sweep(tmp / "sweep");
    fs::create_directories(tmp / "empty-bin");
    const Outcome o = run("report " + q(tmp / "sweep") + " --out " + q(tmp / "rep"),
                          "PATH=" + q(tmp / "empty-bin"));
    INFO(o.output);
    CHECK(o.exit_code != 0);
    CHECK(contains(o.output, "gnuplot"));
    CHECK(contains(o.output, "gnuplot-nox"));
    CHECK_FALSE(fs::exists(tmp / "rep"));
  }

  TEST_CASE("csro report: bad input fails with exit code 2 naming the file") {
    csro::test::TempDir tmp("report-bad");
    fs::create_directories(tmp / "empty" / "sub");
    Outcome o = run("report " + q(tmp / "empty"));
    CHECK(o.exit_code == 2);
    CHECK(contains(o.output, "no run directory"));
    CHECK(contains(o.output, (tmp / "empty").string()));
    CHECK_FALSE(fs::exists(tmp / "empty" / "report"));

    csro::test::write_fake_sweep(tmp / "sweep");
    const fs::path broken = tmp / "sweep" / "point_robot-focal-seed1" / "results.json";
    csro::test::write_bytes(broken, "{\"env\": \"point_robot\",");
    o = run("report " + q(tmp / "sweep") + " --out " + q(tmp / "rep"));
    INFO(o.output);
    CHECK(o.exit_code == 2);
    CHECK(contains(o.output, broken.string()));
    CHECK(contains(o.output, "not valid JSON"));
    CHECK_FALSE(fs::exists(tmp / "rep"));

    o = run("--set algo.meta_batch=8 report " + q(tmp / "sweep"));
    CHECK(o.exit_code == 2);
    CHECK(contains(o.output, "reads no config"));
    o = run("report");
    CHECK(o.exit_code == 2);
  }
}
