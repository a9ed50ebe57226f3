// The run directory names of `csro sweep`: without a grid exactly those of every earlier sweep
// (so they resume); with one, the grid's keys and values, readable and safe in a file name.
#include <string>

#include <doctest/doctest.h>

#include "engine/config/config.hpp"
#include "engine/pipeline/commands.hpp"

namespace pl = csro::pipeline;

namespace {

pl::SweepRun run_of(const std::string& algo, std::int64_t seed,
                    std::vector<std::pair<std::string, std::string>> point) {
  pl::SweepRun r{csro::config::defaults(), std::move(point)};
  r.cfg.algo.name = algo;
  r.cfg.util.seed = seed;
  return r;
}

}  // namespace

TEST_SUITE("unit") {
  TEST_CASE("sweep names: no grid keeps <stem>-<algo>-seed<S>; a grid point names its values") {
    CHECK(pl::sweep_run_name("point_robot_quick", run_of("focal", 3, {})) ==
          "point_robot_quick-focal-seed3");
    CHECK(pl::grid_label({}).empty());
    // a key whose name is the schema's only one goes without its table
    CHECK(
        pl::sweep_run_name("point_robot", run_of("csro", 0, {{"algo.club_loss_weight", "5.0"}})) ==
        "point_robot-csro-club_loss_weight=5.0-seed0");
    // a name two tables share keeps its table; a string loses its quotes; in --grid order
    const pl::SweepRun two =
        run_of("csro", 1, {{"algo.batch_size", "16"}, {"algo.club_negatives", "\"batch\""}});
    CHECK(pl::sweep_run_name("p", two) == "p-csro-algo.batch_size=16-club_negatives=batch-seed1");
    CHECK(pl::grid_label(two.point) == "algo.batch_size=16 club_negatives=batch");
    // a list: brackets and spaces dropped, commas '_'; anything unsafe '_'
    CHECK(pl::sweep_run_name("p", run_of("csro", 0, {{"collect.adam_betas", "[0.9, 0.999]"}})) ==
          "p-csro-adam_betas=0.9_0.999-seed0");
    CHECK(pl::sweep_run_name("p", run_of("csro", 0, {{"env.backend", "\"a/b c\""}})) ==
          "p-csro-backend=a_bc-seed0");
    // negative numbers and exponents stay as they are
    CHECK(pl::sweep_run_name("p", run_of("csro", 0, {{"algo.np_random_steps", "-1"}})) ==
          "p-csro-np_random_steps=-1-seed0");
    CHECK(pl::sweep_run_name("p", run_of("csro", 0, {{"algo.context_lr", "1e-05"}})) ==
          "p-csro-context_lr=1e-05-seed0");
  }
}
