// The report's plain functions, without gnuplot: parsing (with bad input), statistics over
// seeds, PCA, and the markdown and gnuplot text built from fake run directories.
#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include <doctest/doctest.h>

#include "engine/report/aggregate.hpp"
#include "engine/report/pca.hpp"
#include "engine/report/plots.hpp"
#include "engine/report/report.hpp"
#include "engine/report/run_data.hpp"
#include "tests/engine/report/fake_run.hpp"
#include "tests/support/error_text.hpp"
#include "tests/support/temp_dir.hpp"

namespace fs = std::filesystem;
using namespace csro::report;
using csro::test::catch_error;

namespace {

const std::string kHeader =
    "Epoch,Number of train steps total,Average_NpOnlineReturn_all_test_tasks,"
    "Average_OfflineReturn_all_test_tasks,Average_OnlineReturn_all_test_tasks,QF Loss\n";

std::vector<Run> load_all(const fs::path& root) {
  std::vector<Run> runs;
  for (const fs::path& d : find_run_dirs({root})) runs.push_back(load_run(d));
  return runs;
}

bool contains(const std::string& text, const std::string& part) {
  return text.find(part) != std::string::npos;
}

}  // namespace

TEST_SUITE("unit") {
  TEST_CASE("report mean_std: sample std over seeds and n=1") {
    const std::vector<double> v = {1, 2, 3, 4};
    const MeanStd m = mean_std(v);
    CHECK(m.n == 4);
    CHECK(m.mean == doctest::Approx(2.5));
    CHECK(m.std == doctest::Approx(std::sqrt(5.0 / 3.0)));  // denominator n - 1
    const std::vector<double> one = {-7.25};
    const MeanStd o = mean_std(one);
    CHECK(o.n == 1);
    CHECK(o.mean == -7.25);
    CHECK(o.std == 0);
    // a large common offset does not eat the spread
    const std::vector<double> big = {1e9 + 1, 1e9 - 1};
    CHECK(mean_std(big).std == doctest::Approx(std::sqrt(2.0)));
  }

  TEST_CASE("report progress.csv: empty cells are iterations without evaluation") {
    const std::string csv = kHeader + "0,10,-3,-2,-4,1\n1,20,,,,1\r\n2,30,-1.5,-0.5,-2.5,1\n\n";
    const Curves c = parse_progress_csv(csv, "p.csv");
    REQUIRE(c.by_protocol[kNpOnline].size() == 2);
    CHECK(c.by_protocol[kNpOnline][0] == std::pair<std::int64_t, double>{10, -3});
    CHECK(c.by_protocol[kNpOnline][1] == std::pair<std::int64_t, double>{30, -1.5});
    CHECK(c.by_protocol[kOffline][1].second == -0.5);
    CHECK(c.by_protocol[kPrior][0].second == -4);  // the "Online" column is the prior protocol
  }

  TEST_CASE("report progress.csv: bad input names the file line and column") {
    auto e = catch_error([] { parse_progress_csv(kHeader + "0,10,-3,-2\n", "p.csv"); });
    CHECK(e.thrown);
    CHECK(e.has("p.csv:2"));
    CHECK(e.has("6 comma-separated cells"));
    e = catch_error([] { parse_progress_csv(kHeader + "0,10,abc,-2,-4,1\n", "p.csv"); });
    CHECK(e.has("p.csv:2"));
    CHECK(e.has("Average_NpOnlineReturn_all_test_tasks"));
    CHECK(e.has("'abc'"));
    e = catch_error(
        [] { parse_progress_csv("Epoch,Number of train steps total\n0,10\n", "p.csv"); });
    CHECK(e.has("p.csv:1"));
    CHECK(e.has("Average_NpOnlineReturn_all_test_tasks"));
    e = catch_error([] { parse_progress_csv("", "p.csv"); });
    CHECK(e.has("an empty file"));
    e = catch_error([] { parse_progress_csv(kHeader + "0,10,,,,1\n", "p.csv"); });
    CHECK(e.has("at least one evaluated iteration"));
  }

  TEST_CASE("report results.json: fields and errors naming the key") {
    csro::test::TempDir tmp("report-results");
    csro::test::write_fake_run(tmp.path(), {});
    const std::string text = csro::test::read_bytes(tmp / "results.json");
    const Results r = parse_results_json(text, "r.json");
    CHECK(r.env == "point_robot");
    CHECK(r.algo == "csro");
    CHECK(r.test_return[kOffline] == -8);
    REQUIRE(r.per_task.size() == 3);
    CHECK(r.per_task[2].task == 10);
    CHECK(r.per_task[2].params.size() == 2);
    REQUIRE(r.stage_seconds.size() == 2);
    CHECK(r.stage_seconds[0].first == "collect");

    auto e = catch_error([] { parse_results_json("{\"env\": ", "r.json"); });
    CHECK(e.has("r.json"));
    CHECK(e.has("not valid JSON"));
    std::string no_offline = text;
    no_offline.replace(no_offline.find("\"offline\"", no_offline.find("test_return")), 9,
                       "\"offlin\"");
    e = catch_error([&] { parse_results_json(no_offline, "r.json"); });
    CHECK(e.has("'test_return.offline'"));
    std::string bad_seed = text;
    bad_seed.replace(bad_seed.find("\"seed\": 0"), 9, "\"seed\": \"x\"");
    e = catch_error([&] { parse_results_json(bad_seed, "r.json"); });
    CHECK(e.has("'seed'"));
    CHECK(e.has("expected an integer"));
  }

  TEST_CASE("report eval.jsonl: the last iteration's run-0 z per task and protocol") {
    csro::test::TempDir tmp("report-eval");
    const csro::test::FakeRun fr;
    csro::test::write_fake_run(tmp.path(), fr);
    std::ifstream in(tmp / "eval.jsonl");
    const Latents l = parse_eval_jsonl(in, "e.jsonl");
    CHECK(l.iteration == 2);
    REQUIRE(l.tasks.size() == 3);
    CHECK(l.tasks[1].task == 6);
    CHECK(l.tasks[1].z_np_online == csro::test::fake_z(fr, 1, 0, 0));
    CHECK(l.tasks[1].z_offline == csro::test::fake_z(fr, 1, 1, 0));

    std::istringstream bad("{\"iteration\": 0, \"task\": 1}\nnot json\n");
    auto e = catch_error([&] { parse_eval_jsonl(bad, "e.jsonl"); });
    CHECK(e.has("e.jsonl"));
    CHECK(e.has("'protocol'"));
    std::istringstream broken("\n{\"iteration\": 0,\n");
    e = catch_error([&] { parse_eval_jsonl(broken, "e.jsonl"); });
    CHECK(e.has("e.jsonl:2"));
    CHECK(e.has("not valid JSON"));
  }

  TEST_CASE("report PCA: variance order and the sign convention on a known point set") {
    // p = a u + b v + c with u = (0.6, 0.8, 0), v = (0, 0, -1), a and b uncorrelated, mean 0
    const double a[5] = {-2, -1, 0, 1, 2}, b[5] = {0.1, -0.2, 0, 0.2, -0.1};
    std::vector<std::vector<double>> pts, flipped;
    for (int i = 0; i < 5; ++i) {
      pts.push_back({1 + 0.6 * a[i], 1 + 0.8 * a[i], 1 - b[i]});
      flipped.push_back({-pts.back()[0], -pts.back()[1], -pts.back()[2]});
    }
    const Pca2 p = pca_2d(pts);
    CHECK(p.variance[0] == doctest::Approx(2.5));    // sum a^2 / (n - 1)
    CHECK(p.variance[1] == doctest::Approx(0.025));  // sum b^2 / (n - 1)
    CHECK(p.total_variance == doctest::Approx(2.525));
    // largest-magnitude entry positive: u as is, v turned to (0, 0, +1)
    CHECK(p.components[0][0] == doctest::Approx(0.6));
    CHECK(p.components[0][1] == doctest::Approx(0.8));
    CHECK(p.components[0][2] == doctest::Approx(0).epsilon(1e-9));
    CHECK(p.components[1][2] == doctest::Approx(1.0));
    for (int i = 0; i < 5; ++i) {
      CHECK(p.projected[static_cast<std::size_t>(i)][0] == doctest::Approx(a[i]));
      CHECK(p.projected[static_cast<std::size_t>(i)][1] == doctest::Approx(-b[i]));
    }
    // the same components whatever the orientation of the input, so plots are reproducible
    const Pca2 q = pca_2d(flipped);
    for (int k = 0; k < 2; ++k)
      for (int j = 0; j < 3; ++j)
        CHECK(
            q.components[static_cast<std::size_t>(k)][static_cast<std::size_t>(j)] ==
            doctest::Approx(p.components[static_cast<std::size_t>(k)][static_cast<std::size_t>(j)])
                .epsilon(1e-9));
    CHECK(q.projected[0][0] == doctest::Approx(-p.projected[0][0]));
    // degenerate inputs still give finite output: one point, and vectors of one number
    const Pca2 single = pca_2d({{1, 2, 3}});
    CHECK(single.projected[0][0] == 0);
    CHECK(single.variance[0] == 0);
    const Pca2 line = pca_2d({{1}, {3}});
    CHECK(line.projected[1][0] == doctest::Approx(1));
    CHECK(line.projected[1][1] == 0);
    CHECK(catch_error([] { pca_2d({{1, 2}, {1}}); }).has("vectors of 2 numbers"));
  }

  TEST_CASE("report find_run_dirs: a run a sweep and a directory with no run") {
    csro::test::TempDir tmp("report-find");
    csro::test::write_fake_sweep(tmp / "sweep");
    fs::create_directories(tmp / "sweep" / "notes");
    const auto dirs = find_run_dirs({tmp / "sweep"});
    REQUIRE(dirs.size() == 4);
    CHECK(dirs[0].filename() == "point_robot-csro-seed0");
    CHECK(dirs[3].filename() == "point_robot-focal-seed1");
    // a run named twice counts once
    CHECK(find_run_dirs({tmp / "sweep" / "point_robot-csro-seed0", tmp / "sweep"}).size() == 4);
    fs::create_directories(tmp / "empty" / "sub");
    auto e = catch_error([&] { find_run_dirs({tmp / "empty"}); });
    CHECK(e.thrown);
    CHECK(e.has((tmp / "empty").string()));
    CHECK(e.has("no run directory"));
    e = catch_error([&] { find_run_dirs({tmp / "missing"}); });
    CHECK(e.has("no such directory"));
  }

  TEST_CASE("report find_run_dirs: a sweep in progress - its unfinished runs are left out, named") {
    csro::test::TempDir tmp("report-unfinished");
    csro::test::write_fake_sweep(tmp / "sweep");
    // a run still training and a `csro collect` output: a resolved config.toml, no results.json
    for (const char* d : {"point_robot-csro-seed2", "collect"}) {
      fs::create_directories(tmp / "sweep" / d);
      std::ofstream(tmp / "sweep" / d / "config.toml") << "# csro resolved config, hash 0\n";
    }
    std::vector<fs::path> unfinished;
    const auto dirs = find_run_dirs({tmp / "sweep"}, &unfinished);
    CHECK(dirs.size() == 4);
    REQUIRE(unfinished.size() == 2);
    CHECK(unfinished[0].filename() == "collect");
    CHECK(unfinished[1].filename() == "point_robot-csro-seed2");
    // without the list they count as runs (and loading one names its missing results.json)
    CHECK(find_run_dirs({tmp / "sweep"}).size() == 6);
    // named as an input, an unfinished run stands for itself
    unfinished.clear();
    CHECK(find_run_dirs({tmp / "sweep" / "collect"}, &unfinished).size() == 1);
    CHECK(unfinished.empty());

    std::vector<Run> runs;
    for (const fs::path& d : dirs) runs.push_back(load_run(d));
    const ReportFiles files = build_report(runs, {}, {tmp / "sweep" / "point_robot-csro-seed2"});
    CHECK(files.markdown.find("Left out, not finished") != std::string::npos);
    CHECK(files.markdown.find("point_robot-csro-seed2") != std::string::npos);
    CHECK(build_report(runs).markdown.find("Left out, not finished") == std::string::npos);
  }

  TEST_CASE("report load_run: missing or corrupt files are named") {
    csro::test::TempDir tmp("report-load");
    csro::test::write_fake_run(tmp / "r", {});
    fs::remove(tmp / "r" / "results.json");
    auto e = catch_error([&] { load_run(tmp / "r"); });
    CHECK(e.has((tmp / "r" / "results.json").string()));
    CHECK(e.has("no such file"));
    csro::test::write_fake_run(tmp / "r", {});
    csro::test::write_bytes(tmp / "r" / "progress.csv", "Epoch\n0\n");
    e = catch_error([&] { load_run(tmp / "r"); });
    CHECK(e.has((tmp / "r" / "progress.csv").string()));
    CHECK(e.has("Number of train steps total"));
    csro::test::write_fake_run(tmp / "r", {});
    fs::remove(tmp / "r" / "trajectories.jsonl");  // optional: older runs lack it
    const Run r = load_run(tmp / "r");
    CHECK_FALSE(r.has_traces);
    CHECK(r.latents.tasks.size() == 3);
  }

  TEST_CASE("report group_runs: conflicting config hashes and a run given twice") {
    csro::test::TempDir tmp("report-group");
    csro::test::FakeRun a, b;
    b.hash = "ffffffffffffffff";
    csro::test::write_fake_run(tmp / "a", a);
    csro::test::write_fake_run(tmp / "b", b);
    const std::vector<Run> runs = {load_run(tmp / "a"), load_run(tmp / "b")};
    auto e = catch_error([&] { group_runs(runs); });
    CHECK(e.has("'config_hash'"));
    CHECK(e.has((tmp / "a" / "results.json").string()));
    CHECK(e.has((tmp / "b" / "results.json").string()));
    CHECK(e.has("ffffffffffffffff"));
    csro::test::write_fake_run(tmp / "b", a);
    const std::vector<Run> twice = {load_run(tmp / "a"), load_run(tmp / "b")};
    CHECK(catch_error([&] { group_runs(twice); }).has("pass each run once"));
  }

  TEST_CASE("report aggregation over seeds: final table numbers and curve bands") {
    csro::test::TempDir tmp("report-agg");
    csro::test::write_fake_sweep(tmp.path());
    const std::vector<Run> runs = load_all(tmp.path());
    const std::vector<Group> groups = group_runs(runs);
    REQUIRE(groups.size() == 2);
    CHECK(groups[0].algo == "csro");
    CHECK(groups[1].algo == "focal");
    const Summary s = summarize(groups[0]);
    CHECK(s.n == 2);
    CHECK(s.final[kNpOnline].mean == doctest::Approx(-11));
    CHECK(s.final[kNpOnline].std == doctest::Approx(std::sqrt(2.0)));
    CHECK(s.final[kOffline].mean == doctest::Approx(-8.5));
    CHECK(s.gap.mean == doctest::Approx(2.5));
    CHECK(s.gap.std == doctest::Approx(std::sqrt(0.5)));
    CHECK(s.wall.mean == doctest::Approx(4.0));
    REQUIRE(s.stages.size() == 2);
    CHECK(s.stages[1].first == "train_eval");
    CHECK(s.stages[1].second.mean == doctest::Approx(2.5));
    const Band b = curve_band(groups[1], kNpOnline);
    CHECK(b.steps == std::vector<std::int64_t>{10, 30});
    CHECK(b.mean[1] == doctest::Approx(-15));
    CHECK(b.mean[0] == doctest::Approx(-17));
    CHECK(b.std[0] == doctest::Approx(std::sqrt(2.0)));
  }

  TEST_CASE("report curve_band: only the steps every seed evaluated") {
    csro::test::TempDir tmp("report-band");
    csro::test::FakeRun a, b;
    b.seed = 1;
    b.hash = "1111111111111111";
    csro::test::write_fake_run(tmp / "a", a);
    csro::test::write_fake_run(tmp / "b", b);
    // seed 1 also evaluated at step 20 and never at step 10
    csro::test::write_bytes(tmp / "b" / "progress.csv",
                            kHeader + "0,10,,,,1\n1,20,-5,-5,-5,1\n2,30,-4,-6,-8,1\n");
    const std::vector<Run> runs = {load_run(tmp / "a"), load_run(tmp / "b")};
    const std::vector<Group> groups = group_runs(runs);
    const Band band = curve_band(groups[0], kOffline);
    CHECK(band.steps == std::vector<std::int64_t>{30});
    CHECK(band.mean[0] == doctest::Approx(-7));
    csro::test::write_bytes(tmp / "b" / "progress.csv", kHeader + "0,11,-5,-5,-5,1\n");
    const std::vector<Run> apart = {load_run(tmp / "a"), load_run(tmp / "b")};
    const std::vector<Group> g2 = group_runs(apart);
    CHECK(catch_error([&] { curve_band(g2[0], kOffline); }).has("shared by every seed"));
  }

  TEST_CASE("report build_report: tables captions and gnuplot scripts") {
    csro::test::TempDir tmp("report-build");
    csro::test::write_fake_sweep(tmp.path());
    const ReportFiles f = build_report(load_all(tmp.path()));
    const std::string& md = f.markdown;
    CHECK(contains(
        md,
        "| csro | 2 | 2 | -11.000 ± 1.414 | -8.500 ± 0.707 | -15.000 ± 0.000 | 2.500 ± 0.707 |"));
    CHECK(contains(
        md,
        "| focal | 2 | 2 | -15.000 ± 1.414 | -9.500 ± 0.707 | -15.000 ± 0.000 | 5.500 ± 0.707 |"));
    CHECK(contains(md, "sample standard deviation (denominator n − 1)"));
    CHECK(contains(md, "| csro | 2 | 1.5 | 2.5 | 4.0 |"));  // stage means
    REQUIRE(f.figures.size() == 4);
    const char* stems[4] = {"point_robot_curves", "point_robot_shift", "point_robot_context",
                            "point_robot_z_pca"};
    for (int i = 0; i < 4; ++i) {
      const Figure& fig = f.figures[static_cast<std::size_t>(i)];
      CHECK(fig.stem == stems[i]);
      CHECK(contains(md, "![Figure " + std::to_string(i + 1) + "](" + fig.stem + ".png)"));
      CHECK(contains(md, "*Figure " + std::to_string(i + 1) + ".*"));
      CHECK(contains(fig.script, "set output '" + fig.stem + ".png'"));
      CHECK(contains(fig.script, "pngcairo"));
      CHECK(contains(fig.script, "set xlabel"));
      CHECK(contains(fig.script, "set ylabel"));
      CHECK(contains(fig.script, "unset multiplot"));
      CHECK_FALSE(fig.data.empty());
      CHECK_FALSE(fig.caption.empty());
    }
    CHECK(contains(f.figures[0].script, "filledcurves"));
    CHECK(contains(f.figures[0].script, "title \"csro (n=2 seeds)\""));
    CHECK(contains(f.figures[2].script, "set size ratio -1"));
    // the first and the middle test task (tasks 2 and 6 of 2, 6, 10) of seed 0 of each algo
    CHECK(contains(f.figures[2].caption, "csro seed 0: task 2 and task 6"));
    CHECK(contains(f.figures[2].caption, "focal seed 0: task 2 and task 6"));
    CHECK(contains(f.figures[3].script, "set cblabel \"goal angle atan2(y, x) [rad]\""));
    CHECK(contains(f.figures[3].caption, "at iteration 2"));
  }

  TEST_CASE(
      "report build_report: one seed prints n=1 and runs without traces skip the context figure") {
    csro::test::TempDir tmp("report-one");
    csro::test::FakeRun r;
    r.traces = false;
    r.env = "cheetah_vel";
    csro::test::write_fake_run(tmp / "r", r);
    const ReportFiles f = build_report({load_run(tmp / "r")});
    CHECK(contains(f.markdown, "-10.000 ± 0 (n=1)"));
    CHECK(contains(f.markdown, "| csro | 1 | 2 | -10.000 ± 0 (n=1) | -8.000 ± 0 (n=1) |"));
    REQUIRE(f.figures.size() == 3);  // no context figure off the point robot
    CHECK(f.figures[2].stem == "cheetah_vel_z_pca");
    CHECK(contains(f.figures[2].script, "first task parameter"));
    CHECK(contains(f.figures[0].script, "title \"csro (n=1 seed)\""));
  }

  TEST_CASE("report plots: names are made safe and strings quoted for gnuplot") {
    CHECK(file_safe("point_robot") == "point_robot");
    CHECK(file_safe("a/b c") == "a_b_c");
    CHECK(task_colour("point_robot", 3, {0.0, 1.0}) == doctest::Approx(std::acos(0.0)));
    CHECK(task_colour("cheetah_vel", 3, {2.5}) == 2.5);
    CHECK(task_colour("cheetah_vel", 3, {}) == 3);
    csro::test::TempDir tmp("report-quote");
    csro::test::FakeRun r;
    r.algo = "my \"algo\"";
    csro::test::write_fake_run(tmp / "r", r);
    const ReportFiles f = build_report({load_run(tmp / "r")});
    CHECK(contains(f.figures[0].script, "title \"my \\\"algo\\\" (n=1 seed)\""));
  }
}
