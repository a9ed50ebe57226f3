// report/meter: each measure of the context-shift meter on synthetic z's with a hand-computed
// answer, the undefined cases (NaN, printed "–"), latents.jsonl's parser and its errors, and
// measure_run on a fake run directory.
#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include <doctest/doctest.h>

#include "engine/report/meter.hpp"
#include "engine/report/run_data.hpp"
#include "tests/engine/report/fake_run.hpp"
#include "tests/support/error_text.hpp"
#include "tests/support/temp_dir.hpp"

namespace fs = std::filesystem;
using namespace csro::report;
using csro::test::catch_error;

TEST_SUITE("unit") {
  TEST_CASE("meter centroid: the mean of the z's") {
    const ZVec c = centroid({{0, 1}, {2, 3}, {4, 8}});
    CHECK(c == ZVec{2, 4});
    CHECK(catch_error([] { centroid({}); }).thrown);
    CHECK(catch_error([] { centroid({{1, 2}, {1}}); }).has("latents of 2 numbers"));
  }

  TEST_CASE("meter identification: the share of z nearer their own centroid than any other") {
    const std::vector<ZVec> c = {{0, 0}, {10, 0}};
    // task 0: (1, 0) is its own (hit), (6, 0) is nearer task 1 (miss);
    // task 1: (9, 0) hit, (5, 0) halfway: a tie is not nearer, so a miss
    const ZByTask z = {{{1, 0}, {6, 0}}, {{9, 0}, {5, 0}}};
    CHECK(identification(c, z) == doctest::Approx(0.5));
    CHECK(identification(c, {{{1, 0}}, {{9, 1}}}) == doctest::Approx(1.0));
    CHECK(identification(c, {{{9, 0}}, {{1, 0}}}) == doctest::Approx(0.0));  // swapped
    // three tasks: nearest of all, not only nearer than one
    const std::vector<ZVec> c3 = {{0, 0}, {10, 0}, {0, 10}};
    CHECK(identification(c3, {{{1, 1}}, {{6, 6}}, {{0, 9}}}) == doctest::Approx(2.0 / 3.0));
    // undefined: one task, or no z
    CHECK(std::isnan(identification({{0, 0}}, {{{1, 0}}})));
    CHECK(std::isnan(identification(c, {{}, {}})));
  }

  TEST_CASE("meter variance ratio: between-task over mean within-task variance") {
    // task 0 runs {0, 2}: mean 1, variance 2; task 1 runs {10, 12}: mean 11, variance 2
    // between: variance of {1, 11} = 50; within: mean of {2, 2} = 2; ratio 25
    const ZByTask z = {{{0, 5}, {2, 5}}, {{10, 5}, {12, 5}}};
    CHECK(variance_ratio(z) == doctest::Approx(25.0));
    // summed over dimensions: the same spread in a second dimension doubles both sums
    const ZByTask z2 = {{{0, 0}, {2, 2}}, {{10, 10}, {12, 12}}};
    CHECK(variance_ratio(z2) == doctest::Approx(25.0));
    // unequal runs per task: within is the mean of each task's own sample variance
    // task 0 {0, 2, 4}: mean 2, var 4; task 1 {10, 12}: mean 11, var 2 -> within 3;
    // between var{2, 11} = 40.5 -> 13.5
    CHECK(variance_ratio({{{0}, {2}, {4}}, {{10}, {12}}}) == doctest::Approx(13.5));
    // no task signal at all: the task means coincide
    CHECK(variance_ratio({{{0}, {2}}, {{2}, {0}}}) == doctest::Approx(0.0));
    // undefined: one run per task (num_evals = 1), one task, no within-task spread
    CHECK(std::isnan(variance_ratio({{{0}}, {{1}}})));
    CHECK(std::isnan(variance_ratio({{{0}, {2}}})));
    CHECK(std::isnan(variance_ratio({{{0}, {0}}, {{1}, {1}}})));
  }

  TEST_CASE("meter eta squared: the share of a task's z variance the label explains") {
    // label A {0, 2}, label B {10, 12}: mean 6, total SS 36+16+16+36 = 104,
    // between SS 2 (1-6)^2 + 2 (11-6)^2 = 100
    CHECK(eta_squared({{{0}, {2}}, {{10}, {12}}}) == doctest::Approx(100.0 / 104.0));
    CHECK(eta_squared({{{0}, {2}}, {{2}, {0}}}) == doctest::Approx(0.0));  // same label means
    CHECK(eta_squared({{{1, 0}, {1, 0}}, {{3, 0}, {3, 0}}}) ==
          doctest::Approx(1.0));  // only the label
    // labels of different draw counts weigh by their counts: A {0} (1 draw), B {3, 3, 3}:
    // mean 2.25, total 5.0625 + 3 * 0.5625 = 6.75 = between
    CHECK(eta_squared({{{0}}, {{3}, {3}, {3}}}) == doctest::Approx(1.0));
    // undefined: one label, no spread
    CHECK(std::isnan(eta_squared({{{0}, {2}}})));
    CHECK(std::isnan(eta_squared({{{1}, {1}}, {{1}}})));
  }

  TEST_CASE("meter leak: eta squared averaged over the tasks where it is defined") {
    const std::vector<std::vector<std::vector<ZVec>>> tasks = {
        {{{1}, {1}}, {{3}, {3}}},  // 1: z is the label
        {{{0}, {2}}, {{2}, {0}}},  // 0: z ignores it
        {{{0}, {5}}},              // one label: undefined, left out
    };
    CHECK(label_leak(tasks) == doctest::Approx(0.5));
    CHECK(std::isnan(label_leak({{{{0}, {5}}}})));
    CHECK(std::isnan(label_leak({})));
  }

  TEST_CASE("meter distance ratio: distance to own centroid over centroid spacing") {
    // centroids 4, 3 and 5 apart: spacing 4; z's at distances 1, 2 and 0: mean 1 -> 0.25
    const std::vector<ZVec> c = {{0, 0}, {4, 0}, {0, 3}};
    CHECK(distance_ratio(c, {{{1, 0}}, {{4, 2}}, {{0, 3}}}) == doctest::Approx(0.25));
    // every (task, run) pair counts once: task 0 with runs at distances 1 and 3 -> (1+3+2+0)/4
    CHECK(distance_ratio(c, {{{1, 0}, {0, 3}}, {{4, 2}}, {{0, 3}}}) == doctest::Approx(1.5 / 4.0));
    CHECK(std::isnan(distance_ratio({{0, 0}}, {{{1, 0}}})));                    // one task
    CHECK(std::isnan(distance_ratio({{1, 1}, {1, 1}}, {{{1, 0}}, {{0, 1}}})));  // no spacing
  }

  TEST_CASE("meter latents.jsonl: the last iteration's draws per task and label") {
    csro::test::TempDir tmp("meter-probe");
    csro::test::FakeRun fr;
    fr.probe = true;
    csro::test::write_fake_run(tmp.path(), fr);
    std::ifstream in(tmp / "latents.jsonl");
    const Probe p = parse_latents_jsonl(in, "l.jsonl");
    CHECK(p.iteration == 2);
    REQUIRE(p.tasks.size() == 3);
    CHECK(p.tasks[1].task == 6);
    CHECK(p.tasks[1].rows == 20);
    REQUIRE(p.tasks[1].offline.size() == 4);
    CHECK(p.tasks[1].offline[3] == csro::test::fake_probe_z(fr, 1, -1, 3));
    REQUIRE(p.tasks[1].labels.size() == 2);
    CHECK(p.tasks[1].labels[1].label == 200);
    CHECK(p.tasks[1].labels[1].z[0] == csro::test::fake_probe_z(fr, 1, 1, 0));

    // an earlier iteration is dropped, labels come out sorted, a later line replaces one
    std::istringstream mixed(
        "{\"iteration\":1,\"task\":0,\"source\":\"offline\",\"label\":null,\"rows\":2,"
        "\"z\":[[9,9]]}\n"
        "{\"iteration\":3,\"task\":0,\"source\":\"label\",\"label\":7,\"rows\":2,\"z\":[[1,1]]}\n"
        "{\"iteration\":3,\"task\":0,\"source\":\"label\",\"label\":5,\"rows\":2,\"z\":[[2,2]]}\n"
        "{\"iteration\":3,\"task\":0,\"source\":\"offline\",\"label\":null,\"rows\":2,"
        "\"z\":[[0,0]]}\n"
        "{\"iteration\":3,\"task\":0,\"source\":\"offline\",\"label\":null,\"rows\":2,"
        "\"z\":[[3,4]]}\n");
    const Probe m = parse_latents_jsonl(mixed, "l.jsonl");
    CHECK(m.iteration == 3);
    REQUIRE(m.tasks.size() == 1);
    CHECK(m.tasks[0].offline == std::vector<ZVec>{{3, 4}});
    REQUIRE(m.tasks[0].labels.size() == 2);
    CHECK(m.tasks[0].labels[0].label == 5);
  }

  TEST_CASE("meter latents.jsonl: bad input names the file, the line and the key") {
    auto parse = [](const std::string& text) {
      return catch_error([&] {
        std::istringstream in(text);
        parse_latents_jsonl(in, "l.jsonl");
      });
    };
    const std::string ok =
        "{\"iteration\":3,\"task\":0,\"source\":\"offline\",\"label\":null,\"rows\":2,"
        "\"z\":[[0,0]]}\n";
    auto e = parse(ok +
                   "{\"iteration\":3,\"task\":0,\"source\":\"label\",\"rows\":2,"
                   "\"z\":[[0,0]]}\n");
    CHECK(e.has("l.jsonl:2"));
    CHECK(e.has("'label'"));
    e = parse(ok +
              "{\"iteration\":3,\"task\":0,\"source\":\"labels\",\"label\":1,\"rows\":2,"
              "\"z\":[[0,0]]}\n");
    CHECK(e.has("l.jsonl:2"));
    CHECK(e.has("'source'"));
    e = parse(ok +
              "{\"iteration\":3,\"task\":0,\"source\":\"label\",\"label\":1,\"rows\":2,"
              "\"z\":[[0,0],[0]]}\n");
    CHECK(e.has("l.jsonl:2"));
    CHECK(e.has("'z[1]'"));
    CHECK(e.has("latent of 2 numbers"));
    e = parse(ok +
              "{\"iteration\":3,\"task\":0,\"source\":\"label\",\"label\":1,\"rows\":0,"
              "\"z\":[[0,0]]}\n");
    CHECK(e.has("'rows'"));
    e = parse(ok +
              "{\"iteration\":3,\"task\":0,\"source\":\"label\",\"label\":1,\"rows\":2,"
              "\"z\":[[0,\"x\"]]}\n");
    CHECK(e.has("'z[0]'"));
    e = parse(ok +
              "{\"iteration\":3,\"task\":0,\"source\":\"offline\",\"label\":4,\"rows\":2,"
              "\"z\":[[0,0]]}\n");
    CHECK(e.has("'label'"));
    CHECK(e.has("null"));
    e = parse(ok + "{\"iteration\":3,\n");
    CHECK(e.has("l.jsonl:2"));
    CHECK(e.has("not valid JSON"));
    e = parse(
        "{\"iteration\":3,\"task\":4,\"source\":\"label\",\"label\":1,\"rows\":2,\"z\":[[0]]}\n");
    CHECK(e.has("an \"offline\" line for task 4"));
    CHECK(parse("").has("no such line"));
  }

  TEST_CASE("meter eval.jsonl: every run of every protocol is kept") {
    csro::test::TempDir tmp("meter-eval");
    const csro::test::FakeRun fr;
    csro::test::write_fake_run(tmp.path(), fr);
    std::ifstream in(tmp / "eval.jsonl");
    const Latents l = parse_eval_jsonl(in, "e.jsonl");
    REQUIRE(l.tasks.size() == 3);
    for (int p = 0; p < kNumProtocols; ++p) {
      const auto& runs = l.tasks[2].runs[static_cast<std::size_t>(p)];
      REQUIRE(runs.size() == 2);
      CHECK(runs[1] == csro::test::fake_z(fr, 2, p, 1));
    }
    // the runs in run order whatever the line order, and a z of another width is an error
    std::istringstream swapped(
        "{\"iteration\":0,\"task\":0,\"protocol\":\"np_online\",\"run\":1,\"episodes\":[{\"z\":[1]}"
        "]}\n"
        "{\"iteration\":0,\"task\":0,\"protocol\":\"np_online\",\"run\":0,\"episodes\":[{\"z\":[0]}"
        "]}\n"
        "{\"iteration\":0,\"task\":0,\"protocol\":\"offline\",\"run\":0,\"episodes\":[{\"z\":[5]}]}"
        "\n");
    const Latents s = parse_eval_jsonl(swapped, "e.jsonl");
    CHECK(s.tasks[0].runs[kNpOnline] == std::vector<ZVec>{{0}, {1}});
    CHECK(s.tasks[0].runs[kPrior].empty());
    CHECK(s.tasks[0].z_np_online == ZVec{0});
    std::istringstream wide(
        "{\"iteration\":0,\"task\":0,\"protocol\":\"np_online\",\"run\":0,\"episodes\":[{\"z\":[1]}"
        "]}\n"
        "{\"iteration\":0,\"task\":0,\"protocol\":\"prior\",\"run\":0,\"episodes\":[{\"z\":[0,1]}]}"
        "\n");
    auto e = catch_error([&] { parse_eval_jsonl(wide, "e.jsonl"); });
    CHECK(e.has("e.jsonl:2"));
    CHECK(e.has("latent of 1 numbers"));
  }

  TEST_CASE("meter measure_run: a fake run with and without latents.jsonl") {
    csro::test::TempDir tmp("meter-run");
    csro::test::FakeRun fr;
    fr.probe = true;
    csro::test::write_fake_run(tmp / "r", fr);
    const Run run = load_run(tmp / "r");
    REQUIRE(run.has_probe);
    const RunMeter m = measure_run(run);
    // the fake z's of a task sit within 0.05 of its offline z while the tasks are about 1 apart
    for (int p = 0; p < kNumProtocols; ++p) {
      CAPTURE(p);
      CHECK(m.identification[static_cast<std::size_t>(p)] == doctest::Approx(1.0));
      CHECK(m.variance_ratio[static_cast<std::size_t>(p)] > 1000);
      CHECK(m.distance_ratio[static_cast<std::size_t>(p)] < 0.2);
    }
    // leak: per task, labels 0.1 apart in dimension 1, draws 0.001 apart in dimension 0
    const double between = 2 * 4 * 0.05 * 0.05;
    const double within = 2 * (2 * 0.0015 * 0.0015 + 2 * 0.0005 * 0.0005);
    CHECK(m.leak == doctest::Approx(between / (between + within)));

    fs::remove(tmp / "r" / "latents.jsonl");
    const RunMeter none = measure_run(load_run(tmp / "r"));
    CHECK(std::isnan(none.identification[kNpOnline]));
    CHECK(std::isnan(none.distance_ratio[kOffline]));
    CHECK(std::isnan(none.leak));
    CHECK(none.variance_ratio[kNpOnline] == doctest::Approx(m.variance_ratio[kNpOnline]));
  }

  TEST_CASE("meter load_run: latents.jsonl must match eval.jsonl") {
    csro::test::TempDir tmp("meter-match");
    csro::test::FakeRun fr;
    fr.probe = true;
    csro::test::write_fake_run(tmp / "r", fr);
    const std::string good = csro::test::read_bytes(tmp / "r" / "latents.jsonl");
    std::string other = good;
    for (std::size_t at = other.find("\"iteration\":2"); at != std::string::npos;
         at = other.find("\"iteration\":2", at))
      other.replace(at, 13, "\"iteration\":1");
    csro::test::write_bytes(tmp / "r" / "latents.jsonl", other);
    auto e = catch_error([&] { load_run(tmp / "r"); });
    CHECK(e.has((tmp / "r" / "latents.jsonl").string()));
    CHECK(e.has("'iteration'"));
    // a test task of eval.jsonl without probe lines
    std::string fewer;
    std::istringstream lines(good);
    for (std::string line; std::getline(lines, line);)
      if (line.find("\"task\":10") == std::string::npos) fewer += line + "\n";
    csro::test::write_bytes(tmp / "r" / "latents.jsonl", fewer);
    e = catch_error([&] { load_run(tmp / "r"); });
    CHECK(e.has("test task 10"));
  }
}
