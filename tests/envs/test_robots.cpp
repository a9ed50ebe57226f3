// The robot list (envs/robots.hpp): each robot's learner shape is spec 6.1's, every registered
// env carries its robot's shape, and the report's task scalar of each robot.
#include <cmath>
#include <numbers>
#include <string_view>
#include <vector>

#include <doctest/doctest.h>

#include "envs/registry.hpp"
#include "envs/robots.hpp"

namespace envs = csro::envs;

TEST_SUITE("unit") {
  TEST_CASE("robots: the learner shapes are spec 6.1's (latent_size, use_next_obs_in_context)") {
    struct Shape {
      std::string_view name;
      int latent;
      bool next_obs_in_context;
    };
    // csro-algorithm.md 6.1: L = 40 only for walker; s' in the context for hopper and walker
    const Shape spec[] = {{"point_robot", 20, false},       {"cheetah_vel", 20, false},
                          {"ant_goal", 20, false},          {"humanoid_dir", 20, false},
                          {"hopper_rand_params", 20, true}, {"walker_rand_params", 40, true}};
    CHECK(envs::kRobotInfos.size() == std::size(spec));
    for (const Shape& s : spec) {
      CAPTURE(s.name);
      const envs::RobotInfo* robot = envs::find_robot(s.name);
      REQUIRE(robot != nullptr);
      CHECK(robot->latent == s.latent);
      CHECK(robot->next_obs_in_context == s.next_obs_in_context);
    }
    // and every backend's env of a robot states the same shape (the registry also asserts it)
    for (const envs::EnvInfo& e : envs::kEnvInfos) {
      CAPTURE(e.name);
      CAPTURE(e.backend);
      const envs::RobotInfo* robot = envs::find_robot(e.name);
      REQUIRE(robot != nullptr);
      CHECK(e.latent == robot->latent);
      CHECK(e.next_obs_in_context == robot->next_obs_in_context);
    }
    CHECK(envs::find_robot("point-robot") == nullptr);
  }

  TEST_CASE("robots: every name once in the known names, and each has an env") {
    const std::string known = envs::known_env_names();
    CHECK(known ==
          "point_robot, cheetah_vel, ant_goal, humanoid_dir, hopper_rand_params, "
          "walker_rand_params");
    for (const envs::RobotInfo& robot : envs::kRobotInfos) {
      CAPTURE(robot.name);
      CHECK(envs::find_env(robot.name) != nullptr);
    }
  }

  TEST_CASE("robots: the report's task scalar and the context figure") {
    const envs::RobotInfo* point = envs::find_robot("point_robot");
    REQUIRE(point != nullptr);
    const std::vector<double> goal{0.0, 1.0};
    CHECK(point->task_scalar.of(goal) == doctest::Approx(std::numbers::pi / 2));
    CHECK(point->task_scalar.label == "goal angle atan2(y, x) [rad]");
    CHECK(point->context_figure);
    for (const envs::RobotInfo& robot : envs::kRobotInfos) {
      if (robot.name == "point_robot") continue;
      CAPTURE(robot.name);
      const std::vector<double> params{2.5, 7.0};
      CHECK(robot.task_scalar.of(params) == 2.5);
      CHECK(robot.task_scalar.label == "first task parameter");
      CHECK_FALSE(robot.context_figure);
    }
  }
}
