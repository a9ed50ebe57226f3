// report/aggregate: runs of one (env, algo) with different configs (a grid sweep) are grouped by
// the keys whose values differ between them, read from each run's config.toml; the same run given
// twice, or two configs config.toml cannot tell apart, still fail with one clear error.
#include <filesystem>
#include <string>
#include <vector>

#include <doctest/doctest.h>

#include "engine/config/config.hpp"
#include "engine/report/aggregate.hpp"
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

// a csro run of the point robot with `toml` after [env] name, its own hash and seed
csro::test::FakeRun grid_run(int seed, const std::string& hash, const std::string& toml) {
  csro::test::FakeRun r;
  r.seed = seed;
  r.hash = hash;
  r.toml = toml;
  return r;
}

}  // namespace

TEST_SUITE("unit") {
  TEST_CASE("report result_keys: hashed keys without util.seed and the keys outside the hash") {
    const auto keys = result_keys(csro::config::defaults());
    auto has = [&](const std::string& k) {
      for (const auto& [key, v] : keys)
        if (key == k) return true;
      return false;
    };
    CHECK(has("algo.club_loss_weight"));
    CHECK(has("data.train_epoch"));
    CHECK(has("collect.seed"));
    for (const char* k :
         {"util.seed", "util.threads", "util.out_dir", "util.checkpoint_every", "data.dir"}) {
      CAPTURE(k);
      CHECK_FALSE(has(k));
    }
  }

  TEST_CASE("report group_runs: a grid over one key makes one group per value") {
    csro::test::TempDir tmp("group-grid");
    // lexically "100" < "25" < "5": the groups must come out by value
    const char* weights[3] = {"100.0", "5.0", "25.0"};
    for (int w = 0; w < 3; ++w)
      for (int s = 0; s < 2; ++s) {
        auto r = grid_run(s, fmt::format("{:016x}", 0x100 + w * 16 + s),
                          fmt::format("[algo]\nclub_loss_weight = {}\n[util]\nthreads = {}\n",
                                      weights[w], 1 + s));  // threads differ: not a key
        r.np_online = -10 - w;
        csro::test::write_fake_run(tmp / fmt::format("pr-csro-w{}-seed{}", w, s), r);
      }
    auto focal = grid_run(0, "00000000000000ff", "[algo]\nname = \"focal\"\n");
    focal.algo = "focal";
    csro::test::write_fake_run(tmp / "pr-focal-seed0", focal);
    std::vector<Run> runs;
    for (const fs::path& d : find_run_dirs({tmp.path()})) runs.push_back(load_run(d));
    const std::vector<Group> groups = group_runs(runs);
    REQUIRE(groups.size() == 4);
    CHECK(groups[0].label == "csro club_loss_weight=5");
    CHECK(groups[1].label == "csro club_loss_weight=25");
    CHECK(groups[2].label == "csro club_loss_weight=100");
    CHECK(groups[3].label == "focal");  // one config: no keys
    REQUIRE(groups[0].keys.size() == 1);
    CHECK(groups[0].keys[0] == std::pair<std::string, std::string>{"algo.club_loss_weight", "5.0"});
    for (int g = 0; g < 3; ++g) {
      REQUIRE(groups[static_cast<std::size_t>(g)].runs.size() == 2);
      CHECK(groups[static_cast<std::size_t>(g)].runs[1]->results.seed == 1);
    }
    CHECK(summarize(groups[0]).final[kNpOnline].mean == doctest::Approx(-11));  // weight 5.0

    // the report names the groups by their labels
    const ReportFiles f = build_report(runs);
    CHECK(contains(f.markdown, "| csro club_loss_weight=5 | 2 | 2 | -11.000 ± 0.000 |"));
    CHECK(contains(f.markdown, "| csro club_loss_weight=100 | 2 | 2 | -10.000 ± 0.000 |"));
    CHECK(contains(f.figures[0].script, "title \"csro club_loss_weight=25 (n=2 seeds)\""));
  }

  TEST_CASE("report group_runs: two differing keys, and short names that clash") {
    csro::test::TempDir tmp("group-two");
    const std::string tomls[3] = {
        "[algo]\nclub_loss_weight = 5.0\nz_loss_weight = 10.0\n",
        "[algo]\nclub_loss_weight = 5.0\nz_loss_weight = 1.0\n",
        "[algo]\nclub_loss_weight = 25.0\nz_loss_weight = 1.0\n",
    };
    for (int i = 0; i < 3; ++i)
      csro::test::write_fake_run(tmp / fmt::format("r{}", i),
                                 grid_run(0, fmt::format("{:016x}", 0x200 + i), tomls[i]));
    // seed differs only: the same group as r1
    csro::test::write_fake_run(tmp / "r3", grid_run(7, "0000000000000201", tomls[1]));
    std::vector<Run> runs;
    for (const fs::path& d : find_run_dirs({tmp.path()})) runs.push_back(load_run(d));
    const std::vector<Group> groups = group_runs(runs);
    REQUIRE(groups.size() == 3);
    CHECK(groups[0].label == "csro club_loss_weight=5 z_loss_weight=1");
    CHECK(groups[0].runs.size() == 2);
    CHECK(groups[1].label == "csro club_loss_weight=5 z_loss_weight=10");
    CHECK(groups[2].label == "csro club_loss_weight=25 z_loss_weight=1");

    // the same short name in two tables: the full keys
    csro::test::TempDir tmp2("group-clash");
    csro::test::write_fake_run(tmp2 / "a", grid_run(0, "0000000000000301",
                                                    "[algo]\nbatch_size = 32\n[collect]\n"
                                                    "batch_size = 64\n"));
    csro::test::write_fake_run(tmp2 / "b", grid_run(0, "0000000000000302",
                                                    "[algo]\nbatch_size = 16\n[collect]\n"
                                                    "batch_size = 128\n"));
    const std::vector<Run> clash = {load_run(tmp2 / "a"), load_run(tmp2 / "b")};
    const std::vector<Group> cg = group_runs(clash);
    REQUIRE(cg.size() == 2);
    CHECK(cg[0].label == "csro algo.batch_size=16 collect.batch_size=128");
  }

  TEST_CASE("report group_runs: the same run twice and configs that cannot be told apart") {
    csro::test::TempDir tmp("group-twice");
    const auto a = grid_run(0, "0000000000000401", "[algo]\nclub_loss_weight = 5.0\n");
    csro::test::write_fake_run(tmp / "a", a);
    csro::test::write_fake_run(tmp / "b", a);
    const std::vector<Run> twice = {load_run(tmp / "a"), load_run(tmp / "b")};
    auto e = catch_error([&] { group_runs(twice); });
    CHECK(e.has("pass each run once"));
    CHECK(e.has((tmp / "a" / "results.json").string()));

    // different hashes, the same config.toml (a key this build does not read)
    csro::test::write_fake_run(tmp / "b",
                               grid_run(0, "0000000000000402", "[algo]\nclub_loss_weight = 5.0\n"));
    const std::vector<Run> apart = {load_run(tmp / "a"), load_run(tmp / "b")};
    e = catch_error([&] { group_runs(apart); });
    CHECK(e.has("'config_hash'"));
    CHECK(e.has("0000000000000402"));
    CHECK(e.has("show no differing key"));

    // no config.toml to tell different hashes apart
    fs::remove(tmp / "b" / "config.toml");
    const std::vector<Run> blind = {load_run(tmp / "a"), load_run(tmp / "b")};
    CHECK_FALSE(blind[1].config.has_value());
    e = catch_error([&] { group_runs(blind); });
    CHECK(e.has((tmp / "b" / "config.toml").string()));
    CHECK(e.has("no such file"));
  }

  TEST_CASE("report load_run: config.toml is read and must be of the run's hash") {
    csro::test::TempDir tmp("group-config");
    csro::test::write_fake_run(tmp / "r", grid_run(0, "0000000000000501",
                                                   "[algo]\nclub_loss_weight = 5.0\n[data]\n"
                                                   "dir = \"somewhere\"\n"));
    const Run r = load_run(tmp / "r");
    REQUIRE(r.config.has_value());
    CHECK(r.config->algo.club_loss_weight == 5.0);
    CHECK(r.config->data.dir == "somewhere");
    csro::test::write_bytes(tmp / "r" / "config.toml",
                            "# csro resolved config, hash 00000000000000aa\n[env]\n");
    auto e = catch_error([&] { load_run(tmp / "r"); });
    CHECK(e.has((tmp / "r" / "config.toml").string() + ":1"));
    CHECK(e.has("0000000000000501"));
    CHECK(e.has("00000000000000aa"));
    csro::test::write_bytes(tmp / "r" / "config.toml",
                            "# csro resolved config, hash 0000000000000501\n[algo]\nno_such = 1\n");
    e = catch_error([&] { load_run(tmp / "r"); });
    CHECK(e.has((tmp / "r" / "config.toml").string()));
    CHECK(e.has("no_such"));
  }
}
