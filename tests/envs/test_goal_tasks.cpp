// The ant-goal and humanoid-dir task tables (environments.md 2.3, 2.4).
#include <cmath>
#include <numbers>

#include <doctest/doctest.h>

#include "envs/common/goal_tasks.hpp"
#include "envs/common/numpy_random.hpp"

using namespace csro::envs;

TEST_SUITE("unit") {
  TEST_CASE("goal tasks: ant goals lie on the radius-2 circle at 2 pi k / n") {
    const std::vector<float> g = ant_goals(TaskFamily{.n_tasks = 40});
    REQUIRE(g.size() == 80);
    for (int k = 0; k < 40; ++k) {
      const double phi = 2.0 * std::numbers::pi * k / 40;
      CHECK(g[2 * k] == doctest::Approx(2.0 * std::cos(phi)).epsilon(1e-6));
      CHECK(g[2 * k + 1] == doctest::Approx(2.0 * std::sin(phi)).epsilon(1e-6));
    }
    CHECK(g[0] == 2.0f);
    CHECK(g[1] == 0.0f);
  }

  TEST_CASE("goal tasks: randomized tables follow numpy's seeded uniform and the seed") {
    const TaskFamily f{.n_tasks = 5, .randomize = true, .seed = 1334};
    const std::vector<float> g = ant_goals(f), d = humanoid_directions(f);
    NumpyRandom np(1334);
    for (int k = 0; k < 5; ++k) {
      const double phi = np.uniform(0.0, 2.0 * std::numbers::pi);
      CHECK(d[k] == doctest::Approx(phi).epsilon(1e-6));
      CHECK(std::hypot(g[2 * k], g[2 * k + 1]) == doctest::Approx(2.0).epsilon(1e-5));
    }
    CHECK(humanoid_directions(TaskFamily{.n_tasks = 5, .randomize = true, .seed = 7}) != d);
    const std::vector<float> grid = humanoid_directions(TaskFamily{.n_tasks = 4});
    CHECK(grid == std::vector<float>{0.0f, static_cast<float>(std::numbers::pi / 2),
                                     static_cast<float>(std::numbers::pi),
                                     static_cast<float>(3 * std::numbers::pi / 2)});
  }
}
