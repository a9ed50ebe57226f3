// dist::run_units in one process (the MPI paths: tests/integration/test_mpi.cpp): every unit runs
// once, records come back in unit order, and a failing unit stops the handing out and is rethrown.
#include <atomic>
#include <stdexcept>
#include <string>
#include <vector>

#include <doctest/doctest.h>

#include "engine/core/thread_pool.hpp"
#include "engine/dist/work_queue.hpp"
#include "engine/dist/world.hpp"

using csro::ThreadPool;
using csro::dist::Job;
using csro::dist::Reach;
using csro::dist::run_units;
using csro::dist::UnitRecord;

TEST_SUITE("unit") {
  TEST_CASE("run_units: each unit once - records in unit order - on_done counts every unit") {
    CHECK_FALSE(csro::dist::distributed());  // no launcher started the test binary
    for (int threads : {1, 2, 3}) {
      CAPTURE(threads);
      ThreadPool pool(threads);
      std::vector<std::atomic<int>> runs(17);
      std::size_t last_done = 0;
      const Job job{.units = runs.size(),
                    .work =
                        [&](std::size_t u) {
                          ++runs[u];
                          return "payload " + std::to_string(u * u);
                        },
                    .name = [](std::size_t u) { return "unit " + std::to_string(u); },
                    .on_done = [&](const UnitRecord&, std::size_t done) { last_done = done; }};
      // Reach::all_ranks without mpirun is the one process
      const std::vector<UnitRecord> records = run_units(job, pool, Reach::all_ranks);
      REQUIRE(records.size() == runs.size());
      CHECK(last_done == runs.size());
      for (std::size_t u = 0; u < runs.size(); ++u) {
        CHECK(runs[u] == 1);
        CHECK(records[u].unit == u);
        CHECK(records[u].rank == 0);
        CHECK(records[u].payload == "payload " + std::to_string(u * u));
        CHECK(records[u].finished >= records[u].handed_out);
      }
      const std::string csv = csro::dist::assignment_csv(job, records);
      CHECK(csv.rfind("unit,name,rank,handed_out_s,finished_s\n0,unit 0,0,", 0) == 0);
      CHECK(csv.find("\n3,unit 3,0,") != std::string::npos);
    }
  }

  TEST_CASE("run_units: a failing unit stops the handing out and its own exception is rethrown") {
    ThreadPool pool(1);  // one worker: units run in order, so what ran is known exactly
    std::vector<int> ran;
    const Job job{.units = 10, .work = [&](std::size_t u) -> std::string {
                    ran.push_back(static_cast<int>(u));
                    if (u == 4 || u == 6)
                      throw std::runtime_error("unit " + std::to_string(u) + " broke");
                    return {};
                  }};
    CHECK_THROWS_WITH_AS(run_units(job, pool, Reach::this_process), "unit 4 broke",
                         std::runtime_error);
    CHECK(ran == std::vector<int>{0, 1, 2, 3, 4});  // unit 5 onwards never handed out

    // with 2 workers the lowest failing unit among those that ran is the one rethrown
    ThreadPool two(2);
    const Job both{.units = 2, .work = [](std::size_t u) -> std::string {
                     throw std::runtime_error("unit " + std::to_string(u));
                   }};
    CHECK_THROWS_WITH_AS(run_units(both, two, Reach::this_process), "unit 0", std::runtime_error);
  }
}
