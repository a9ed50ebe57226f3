// collect/logs: a task's log is written and read back to the same rows (and the same bytes), and
// a damaged or foreign log is an error naming the file and the line.
#include <cmath>
#include <limits>
#include <string>
#include <vector>

#include <doctest/doctest.h>

#include "engine/collect/logs.hpp"
#include "engine/core/error.hpp"
#include "tests/support/error_text.hpp"
#include "tests/support/temp_dir.hpp"

using csro::collect::EvalRow;
using csro::test::catch_error;

namespace {

const std::string kHeader = "task,label,step,det_return,sample_return_mean\n";

std::vector<EvalRow> sample_rows() {
  const double nan = std::numeric_limits<double>::quiet_NaN();
  return {{2, 100, 120, -20.5, nan}, {2, 200, 220, -7.125, -9.0625}};
}

}  // namespace

TEST_SUITE("unit") {
  TEST_CASE("task log: rows read back as written, NaN included, and the bytes are the writer's") {
    csro::test::TempDir dir("collect-log");
    const auto path = dir / "task_02.csv";
    csro::collect::write_task_log(path, sample_rows());
    CHECK(csro::test::read_bytes(path) ==
          kHeader + "2,100,120,-20.5,nan\n2,200,220,-7.125,-9.0625\n");
    const std::vector<EvalRow> back = csro::collect::read_task_log(path, 2);
    REQUIRE(back.size() == 2);
    CHECK(back[0].label == 100);
    CHECK(back[0].step == 120);
    CHECK(back[0].det_return == -20.5);
    CHECK(std::isnan(back[0].sample_return_mean));
    CHECK(back[1].sample_return_mean == -9.0625);
  }

  TEST_CASE("task log: another task, a changed header or row, or a missing cell names the line") {
    csro::test::TempDir dir("collect-log-bad");
    const auto path = dir / "task_02.csv";
    auto error_for = [&](const std::string& text, int task = 2) {
      csro::test::write_bytes(path, text);
      return catch_error([&] { (void)csro::collect::read_task_log(path, task); });
    };
    const std::string good = kHeader + "2,100,120,-20.5,nan\n";
    CHECK_FALSE(error_for(good).thrown);

    auto e = error_for(good, 3);  // the log of another task
    CAPTURE(e.text);
    CHECK(e.has("task_02.csv:2:"));
    CHECK(e.has("rows of task 3"));
    e = error_for("task,label,step,det,sample\n");
    CHECK(e.has("task_02.csv:1:"));
    e = error_for(good + "2,200,220,-7.1250,nan\n");  // not as the writer prints it
    CHECK(e.has("task_02.csv:3:"));
    e = error_for(good + "2,200,220,-7.125\n");  // a cell missing
    CHECK(e.has("task_02.csv:3:"));
    CHECK(e.has("5 comma-separated cells"));
    e = error_for("");
    CHECK(e.has("an empty file"));
    CHECK(catch_error([&] { (void)csro::collect::read_task_log(dir / "none.csv", 2); }).thrown);
  }

  TEST_CASE("timing: encode and decode are inverse") {
    csro::collect::TaskTiming t;
    t.task = 4;
    t.env_steps = 4000;
    t.updates = 3900;
    t.wall_seconds = 12.25;
    t.update_seconds = 8.5;
    t.update_flops = 1.5e12;
    t.eval_wall = {{1000, 2.5}, {2000, 5.75}};
    const csro::collect::TaskTiming back =
        csro::collect::decode_timing(csro::collect::encode_timing(t));
    CHECK(back.task == 4);
    CHECK(back.updates == 3900);
    CHECK(back.update_flops == 1.5e12);
    CHECK(back.eval_wall == t.eval_wall);
  }
}
