// report/run_data: progress.csv read through core/csv (quoted cells as any CSV writer may leave
// them, and the reader's errors naming the file, the line and the column).
#include <string>

#include <doctest/doctest.h>

#include "engine/report/run_data.hpp"
#include "tests/support/error_text.hpp"

using namespace csro::report;
using csro::test::catch_error;

namespace {

const std::string kHeader =
    "Epoch,Number of train steps total,Average_NpOnlineReturn_all_test_tasks,"
    "Average_OfflineReturn_all_test_tasks,Average_OnlineReturn_all_test_tasks,QF Loss\n";

}  // namespace

TEST_SUITE("unit") {
  TEST_CASE("run data progress.csv: quoted header and cells read as their contents") {
    const std::string csv =
        "Epoch,\"Number of train steps total\",Average_NpOnlineReturn_all_test_tasks,"
        "Average_OfflineReturn_all_test_tasks,Average_OnlineReturn_all_test_tasks,\"QF, Loss\"\n"
        "0,\"10\",-3,\"-2\",-4,\"1,5\"\n";
    const Curves c = parse_progress_csv(csv, "p.csv");
    REQUIRE(c.by_protocol[kNpOnline].size() == 1);
    CHECK(c.by_protocol[kNpOnline][0] == std::pair<std::int64_t, double>{10, -3});
    CHECK(c.by_protocol[kOffline][0].second == -2);
  }

  TEST_CASE("run data progress.csv: a broken quote names the file, line and column") {
    auto e = catch_error(
        [] { parse_progress_csv(kHeader + "0,10,-3,-2,-4,1\n1,\"20,,,,1\n", "p.csv"); });
    CAPTURE(e.text);
    CHECK(e.has("p.csv:3:3:"));
    e = catch_error([] { parse_progress_csv(kHeader + "0,10,-3,-2,-4,1,7\n", "p.csv"); });
    CHECK(e.has("p.csv:2:"));
    CHECK(e.has("6 comma-separated cells"));
  }
}
