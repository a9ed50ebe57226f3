// report/data_diag: the "Data" section's pieces on a tiny synthetic collection: collect.csv read
// (and its errors), the goal alignment of hand-placed point-robot transitions, the summaries per
// label, where a run's collection is looked for, and the section and figure build_report makes.
#include <cmath>
#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

#include <doctest/doctest.h>

#include "engine/report/data_diag.hpp"
#include "engine/report/report.hpp"
#include "engine/report/run_data.hpp"
#include "tests/engine/report/fake_run.hpp"
#include "tests/support/error_text.hpp"
#include "tests/support/temp_dir.hpp"

namespace fs = std::filesystem;
using namespace csro::report;
using csro::test::catch_error;
using csro::test::collection_toml;
using csro::test::hand_task;
using csro::test::kCollectCsv;
using csro::test::write_collection;

namespace {

bool contains(const std::string& text, const std::string& part) {
  return text.find(part) != std::string::npos;
}

}  // namespace

TEST_SUITE("unit") {
  TEST_CASE("data collect.csv: rows with nan, and errors naming the line and column") {
    const auto rows = parse_collect_csv(kCollectCsv, "c.csv");
    REQUIRE(rows.size() == 6);
    CHECK(rows[1].task == 0);
    CHECK(rows[1].label == 200);
    CHECK(rows[1].det_return == -10);
    CHECK(std::isnan(rows[0].sample_return));
    auto e = catch_error([] { parse_collect_csv("task,label,step,det_return\n", "c.csv"); });
    CHECK(e.has("c.csv:1"));
    CHECK(e.has("'sample_return_mean'"));
    e = catch_error([] {
      parse_collect_csv("task,label,step,det_return,sample_return_mean\n0,1x,1,2,3\n", "c.csv");
    });
    CHECK(e.has("c.csv:2"));
    CHECK(e.has("'label'"));
    CHECK(e.has("'1x'"));
    e = catch_error([] {
      parse_collect_csv("task,label,step,det_return,sample_return_mean\n0,1,1,inf,3\n", "c.csv");
    });
    CHECK(e.has("'det_return'"));
  }

  TEST_CASE("data goal alignment: the cosine of a with goal - s per label, near and far") {
    const csro::test::HandTask t = hand_task();
    const float goal[2] = {1, 0};
    const auto a = goal_alignment(3, t.arrays(), 2, 2, goal);
    REQUIRE(a.size() == 3);
    CHECK(a[0].task == 3);
    CHECK(a[0].label == 100);
    CHECK(a[0].n_all == 2);
    CHECK(a[0].cos_all == doctest::Approx((1.0 - 0.5 / std::sqrt(1.25)) / 2));
    CHECK(a[0].n_near == 1);
    CHECK(a[0].cos_near == doctest::Approx(1.0));
    CHECK(a[1].label == 200);
    CHECK(a[1].n_all == 1);  // the zero action is left out
    CHECK(a[1].cos_all == doctest::Approx(-1.0));
    CHECK(a[1].cos_near == doctest::Approx(-1.0));
    CHECK(a[2].n_near == 0);  // |s| = 0.71
    CHECK(std::isnan(a[2].cos_near));
    CHECK(a[2].cos_all == doctest::Approx(1.0));  // (1, -1) against (0.5, -0.5)
    // a wider radius takes the (0, 0.5) transition in
    const auto wide = goal_alignment(3, t.arrays(), 2, 2, goal, 0.6);
    CHECK(wide[0].n_near == 2);
  }

  TEST_CASE("data summaries: per label mean and std over tasks of the finite values") {
    const auto r = label_returns(parse_collect_csv(kCollectCsv, "c.csv"));
    REQUIRE(r.size() == 3);
    CHECK(r[0].label == 100);
    CHECK(r[0].det.mean == doctest::Approx(-19));
    CHECK(r[0].det.std == doctest::Approx(std::sqrt(2.0)));
    CHECK(r[0].sample.n == 0);  // nan in every task
    CHECK(r[2].sample.mean == doctest::Approx(-6));
    const std::vector<TaskAlignment> al = {{0, 100, 1.0, 0.5, 10, 2},
                                           {1, 100, 0.0, std::nan(""), 4, 0}};
    const auto l = label_alignment(al);
    REQUIRE(l.size() == 1);
    CHECK(l[0].all.mean == doctest::Approx(0.5));
    CHECK(l[0].all.n == 2);
    CHECK(l[0].near.n == 1);
    CHECK(l[0].near.mean == doctest::Approx(0.5));
    CHECK(l[0].n_all == 14);
    CHECK(kept_labels(std::vector<std::int64_t>{800, 1900, 200}) ==
          std::vector<std::int64_t>{800, 1000, 1200, 1400, 1600, 1800});
    CHECK(kept_labels(std::vector<std::int64_t>{1, 2, 0}).empty());
  }

  TEST_CASE("data load_collections: beside the runs, shared, and not found") {
    csro::test::TempDir tmp("data-load");
    const fs::path sweep = tmp / "sweep";
    write_collection(sweep / "collect");
    // data.dir as a sweep writes it: relative to where the sweep ran, here not the cwd
    for (int s = 0; s < 2; ++s) {
      csro::test::FakeRun r;
      r.seed = s;
      r.hash = fmt::format("{:016x}", 0x600 + s);
      r.toml = collection_toml("elsewhere/sweep/collect");
      csro::test::write_fake_run(sweep / fmt::format("pr-csro-seed{}", s), r);
    }
    csro::test::FakeRun lost;
    lost.algo = "focal";
    lost.toml = collection_toml("nowhere/at/all");
    csro::test::write_fake_run(tmp / "other" / "pr-focal-seed0", lost);
    std::vector<Run> runs;
    for (const fs::path& d : find_run_dirs({sweep, tmp / "other"})) runs.push_back(load_run(d));
    REQUIRE(runs.size() == 3);

    const std::vector<Collection> cs = load_collections(runs);
    REQUIRE(cs.size() == 2);
    const Collection& c = cs[0];
    CHECK(c.found);
    CHECK(c.dir == sweep / "collect");
    CHECK(c.runs.size() == 2);  // one collection for both seeds
    CHECK(c.returns.size() == 6);
    CHECK(c.train_labels == std::vector<std::int64_t>{200, 300});
    CHECK(c.eval_labels == std::vector<std::int64_t>{300});
    CHECK(c.planar);
    CHECK(c.alignment_note.empty());
    REQUIRE(c.alignment.size() == 6);  // 2 tasks x 3 labels
    // the mirrored task has the same cosines
    CHECK(c.alignment[3].task == 1);
    CHECK(c.alignment[3].cos_all == doctest::Approx(c.alignment[0].cos_all));
    CHECK_FALSE(cs[1].found);
    CHECK(cs[1].dir == "nowhere/at/all");
    REQUIRE(cs[1].tried.size() == 3);
    CHECK(cs[1].tried[1] == tmp / "other" / "nowhere/at/all");
    CHECK(cs[1].tried[2] == tmp / "other" / "all");

    // the report: a Data section per env with the table and the figure first in the env
    const ReportFiles f = build_report(runs, cs);
    const std::string& md = f.markdown;
    INFO(md);
    CHECK(contains(md, "### Data"));
    CHECK(contains(md, "Collection `" + (sweep / "collect").string() + "`"));
    CHECK(contains(md, "`data.train_epoch` keeps 200, 300; `data.eval_epoch` keeps 300."));
    CHECK(contains(md, "| 100 |  | -19.000 ± 1.414 | – | 0.276 ± 0.000 | 1.000 ± 0.000 | 2 |"));
    CHECK(contains(md, "| 300 | train, test | -5.000 ± 1.414 | -6.000 ± 1.414 |"));
    CHECK(contains(md, "was not found: no collect.csv in"));
    CHECK(contains(md, "`" + (tmp / "other" / "all").string() + "`"));
    REQUIRE(f.figures.size() == 5);
    CHECK(f.figures[0].stem == "point_robot_data");
    CHECK(contains(md, "![Figure 1](point_robot_data.png)"));
    CHECK(contains(f.figures[0].script, "layout 1,2"));
    CHECK(contains(f.figures[0].script, "set object 1 rect from 200,graph 0 to 300,graph 1"));
    CHECK(contains(f.figures[0].data, "# labels data.train_epoch keeps\n# label\n200\n300\n"));
    CHECK(contains(f.figures[0].caption, "2 tasks"));
    bool noted = false;
    for (const std::string& n : f.notes) noted = noted || contains(n, "nowhere/at/all");
    CHECK(noted);

    // a missing dataset is said, not fatal
    fs::remove(sweep / "collect" / "datasets" / "task_01.h5");
    const std::vector<Collection> part = load_collections(runs);
    CHECK(part[0].alignment.size() == 3);
    CHECK(contains(part[0].alignment_note, "1 of the 2 tasks' datasets"));
  }

  TEST_CASE("data load_collections: data.dir empty is the run directory, off-plane envs") {
    csro::test::TempDir tmp("data-own");
    csro::test::FakeRun r;
    r.env = "cheetah_vel";
    csro::test::write_fake_run(tmp / "r", r);
    csro::test::write_bytes(tmp / "r" / "collect.csv", kCollectCsv);
    const std::vector<Run> runs = {load_run(tmp / "r")};
    const std::vector<Collection> cs = load_collections(runs);
    REQUIRE(cs.size() == 1);
    CHECK(cs[0].found);
    CHECK(cs[0].dir == tmp / "r");
    CHECK_FALSE(cs[0].planar);
    CHECK(cs[0].alignment.empty());
    const ReportFiles f = build_report(runs, cs);
    CHECK(contains(f.markdown, "| 200 |  | -11.000 ± 1.414 | -13.000 ± 1.414 |\n"));
    CHECK_FALSE(contains(f.markdown, "cos(a, goal − s) |"));
    CHECK(f.figures[0].stem == "cheetah_vel_data");
    CHECK(contains(f.figures[0].script, "layout 1,1"));
    // a broken collect.csv is an error naming it
    csro::test::write_bytes(tmp / "r" / "collect.csv", "task,label\n0,1\n");
    CHECK(catch_error([&] { load_collections(runs); }).has((tmp / "r" / "collect.csv").string()));
  }
}
