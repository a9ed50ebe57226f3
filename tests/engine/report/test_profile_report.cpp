// The report's profile section: profile.json read with the other parsers' discipline (bad input
// names the file and the key), and the table, the runs without counters and the bar chart that
// build_report makes from fake runs with known counters.
#include <filesystem>
#include <string>
#include <vector>

#include <doctest/doctest.h>
#include <nlohmann/json.hpp>

#include "engine/report/profile_table.hpp"
#include "engine/report/report.hpp"
#include "engine/report/run_data.hpp"
#include "tests/engine/report/fake_run.hpp"
#include "tests/support/error_text.hpp"
#include "tests/support/temp_dir.hpp"

namespace fs = std::filesystem;
using namespace csro::report;
using csro::test::catch_error;

namespace {

bool contains(const std::string& text, const std::string& part) {
  return text.find(part) != std::string::npos;
}

struct FakeCounter {
  std::string name;
  std::int64_t calls;
  double seconds;
};

// profile.json as pipeline/stages.hpp writes it (core/profile.hpp to_json)
std::string profile_text(bool enabled, double wall, const std::vector<FakeCounter>& counters) {
  nlohmann::ordered_json j = {{"version", 1},
                              {"enabled", enabled},
                              {"wall_seconds", wall},
                              {"threads", 2},
                              {"kernel_variant", "avx512"},
                              {"timer", "rdtsc"},
                              {"ticks_per_second", 2.0e9},
                              {"threads_recorded", 2},
                              {"threads_dropped", 0},
                              {"counters", nlohmann::ordered_json::array()}};
  for (const FakeCounter& c : counters)
    j["counters"].push_back(
        {{"name", c.name},
         {"calls", c.calls},
         {"seconds", c.seconds},
         {"mean_us", c.calls > 0 ? c.seconds * 1e6 / static_cast<double>(c.calls) : 0.0},
         {"share", c.seconds / wall}});
  return j.dump(2) + "\n";
}

std::vector<Run> load_all(const fs::path& root) {
  std::vector<Run> runs;
  for (const fs::path& d : find_run_dirs({root})) runs.push_back(load_run(d));
  return runs;
}

}  // namespace

TEST_SUITE("unit") {
  TEST_CASE("report profile.json: read as written, bad input names the file and the key") {
    const std::string good =
        profile_text(true, 10, {{"stage.train", 2, 4.0}, {"kernel.gemm_forward", 100, 2.0}});
    const RunProfile p = parse_profile_json(good, "p.json");
    CHECK(p.enabled);
    CHECK(p.wall_seconds == 10);
    CHECK(p.threads == 2);
    CHECK(p.kernel_variant == "avx512");
    REQUIRE(p.counters.size() == 2);
    CHECK(p.counters[0].name == "stage.train");
    CHECK(p.counters[0].calls == 2);
    CHECK(p.counters[0].seconds == 4.0);
    CHECK(p.counters[0].mean_us == doctest::Approx(2e6));
    CHECK(p.counters[1].share == doctest::Approx(0.2));

    auto edit = [&](auto&& change) {
      nlohmann::json j = nlohmann::json::parse(good);
      change(j);
      return j.dump();
    };
    struct Case {
      std::string text, key, part;
    };
    const std::vector<Case> cases = {
        {"[1, 2]", "", "a JSON object"},
        {"{\"version\": 1", "", "p.json"},
        {edit([](nlohmann::json& j) { j["version"] = 2; }), "version", "found 2"},
        {edit([](nlohmann::json& j) { j.erase("enabled"); }), "enabled", "nothing"},
        {edit([](nlohmann::json& j) { j["wall_seconds"] = -1; }), "wall_seconds", ">= 0"},
        {edit([](nlohmann::json& j) { j["threads"] = 0; }), "threads", ">= 1"},
        {edit([](nlohmann::json& j) { j["kernel_variant"] = ""; }), "kernel_variant", "string"},
        {edit([](nlohmann::json& j) { j["counters"] = 3; }), "counters", "an array"},
        {edit([](nlohmann::json& j) { j["counters"][1]["calls"] = -4; }), "counters[1].calls",
         "found -4"},
        {edit([](nlohmann::json& j) { j["counters"][1]["calls"] = 1.5; }), "counters[1].calls",
         "an integer"},
        {edit([](nlohmann::json& j) { j["counters"][0]["seconds"] = "x"; }), "counters[0].seconds",
         "a finite number"},
        {edit([](nlohmann::json& j) { j["counters"][1]["name"] = "stage.train"; }),
         "counters[1].name", "not given before"},
        {edit([](nlohmann::json& j) { j["counters"][0].erase("share"); }), "counters[0].share",
         "nothing"},
    };
    for (const Case& c : cases) {
      CAPTURE(c.text);
      const auto e = catch_error([&] { parse_profile_json(c.text, "p.json"); });
      CAPTURE(e.text);
      CHECK(e.thrown);
      CHECK(e.exit_code == 2);
      CHECK(e.has("p.json"));
      if (!c.key.empty()) CHECK(e.has(c.key));
      CHECK(e.has(c.part));
    }
    // keys it does not know are ignored; a disabled profile has no counters
    const RunProfile off = parse_profile_json(edit([](nlohmann::json& j) {
                                                j["enabled"] = false;
                                                j["counters"] = nlohmann::json::array();
                                                j["later_key"] = {1, 2};
                                              }),
                                              "p.json");
    CHECK_FALSE(off.enabled);
    CHECK(off.counters.empty());
  }

  TEST_CASE("report profile: a table per group, the runs without counters, a bar chart") {
    csro::test::TempDir tmp("report-profile");
    csro::test::write_fake_sweep(tmp.path());
    const fs::path csro0 = tmp / "point_robot-csro-seed0", csro1 = tmp / "point_robot-csro-seed1";
    // csro seed 0: wall 10 s; seed 1: wall 8 s. Means: stage.train 3 calls, share (0.4 + 0.5) / 2,
    // (2e6 + 1e6) / 2 µs; gemm 200 calls, share (0.2 + 0.3) / 2, (20000 + 8000) / 2 µs; env.step
    // never called (left out)
    csro::test::write_bytes(csro0 / "profile.json", profile_text(true, 10,
                                                                 {{"stage.train", 2, 4.0},
                                                                  {"kernel.gemm_forward", 100, 2.0},
                                                                  {"env.step", 0, 0.0}}));
    csro::test::write_bytes(csro1 / "profile.json", profile_text(true, 8,
                                                                 {{"stage.train", 4, 4.0},
                                                                  {"kernel.gemm_forward", 300, 2.4},
                                                                  {"env.step", 0, 0.0}}));
    // focal seed 0 made with CSRO_PROFILE=0, focal seed 1 before the counters existed
    csro::test::write_bytes(tmp / "point_robot-focal-seed0" / "profile.json",
                            profile_text(false, 9, {}));
    const std::vector<Run> runs = load_all(tmp.path());
    const ReportFiles f = build_report(runs);
    const std::string& md = f.markdown;
    INFO(md);
    CHECK(contains(md, "### Profile"));
    CHECK(contains(md, "csro (2 seeds with counters; threads 2; kernels avx512):"));
    CHECK(contains(md, "| counter | calls per run | share of wall time | µs per call |"));
    CHECK(contains(md, "| stage.train | 3 | 45.0 % | 1500000 |"));
    CHECK(contains(md, "| kernel.gemm_forward | 200 | 25.0 % | 14000 |"));
    CHECK_FALSE(contains(md, "| env.step |"));
    CHECK_FALSE(contains(md, "focal ("));  // no table without counters
    CHECK(contains(md,
                   "Without profiling counters: focal seed 0 (made with CSRO_PROFILE=0), "
                   "focal seed 1 (no profile.json)."));
    CHECK(contains(md, "- `stage.train`: the learner's gradient steps"));
    // the figure: one bar series per group with counters, the counters as categories
    REQUIRE(f.figures.size() == 5);
    const Figure& fig = f.figures[0];
    CHECK(fig.stem == "point_robot_profile");
    CHECK(contains(md, "![Figure 1](point_robot_profile.png)"));
    CHECK(contains(fig.data, "\nstage.train 45\n"));
    CHECK(contains(fig.data, "\nkernel.gemm_forward 25\n"));
    CHECK(contains(fig.script, "set style histogram clustered"));
    CHECK(contains(fig.script, "'point_robot_profile.dat' using 2:xtic(1)"));
    CHECK(contains(fig.script, "title \"csro\""));
    CHECK_FALSE(contains(fig.script, "focal"));
    CHECK(contains(fig.script, "set yrange [0:48.6]"));
    CHECK(contains(fig.caption, "do not add up to 100 %"));

    // no run with counters: said so, no figure
    std::vector<const Group*> focal;
    const std::vector<Group> groups = group_runs(runs);
    for (const Group& g : groups)
      if (g.algo == "focal") focal.push_back(&g);
    const ProfileSection none = profile_section("point_robot", focal);
    CHECK_FALSE(none.figure);
    CHECK(contains(none.markdown, "No run of this env has profiling counters"));
  }
}
