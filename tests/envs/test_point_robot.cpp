#include <cmath>
#include <numbers>
#include <vector>

#include <doctest/doctest.h>

#include "envs/point_robot/point_robot.hpp"
#include "envs/registry.hpp"

using csro::envs::PointRobot;

namespace {
float no_noise(void*) {
  return 0.5f;
}
constexpr csro::envs::UniformSource kNoNoise{nullptr, no_noise};
}  // namespace

TEST_SUITE("unit") {
  TEST_CASE("point robot: 40 goals on the upper unit semicircle at k pi / 39") {
    PointRobot env(40);
    REQUIRE(env.task_count() == 40);
    for (int k = 0; k < 40; ++k) {
      const auto g = env.task_params(k);
      const double angle = k * std::numbers::pi / 39.0;
      CHECK(g[0] == doctest::Approx(std::cos(angle)).epsilon(1e-7));
      CHECK(g[1] == doctest::Approx(std::sin(angle)).epsilon(1e-7));
      CHECK(g[1] >= 0.0f);
    }
    CHECK(env.task_params(0)[0] == 1.0f);
    CHECK(env.task_params(39)[0] == -1.0f);
  }

  TEST_CASE("point robot: start at the origin - displacement 0.1 clip(a) - reward after the move") {
    PointRobot env(40);
    env.set_task(0);  // goal (1, 0)
    auto obs = env.reset(kNoNoise);
    CHECK(obs.isZero());
    auto r = env.step(PointRobot::Act(1.0f, 0.0f));
    CHECK(r.obs[0] == doctest::Approx(0.1f));
    CHECK(r.obs[1] == doctest::Approx(0.0f));
    CHECK(r.reward == doctest::Approx(-0.9f));  // distance from (0.1, 0) to (1, 0)
    // actions outside [-1, 1] are clipped to the raw box
    r = env.step(PointRobot::Act(25.0f, -7.0f));
    CHECK(r.obs[0] == doctest::Approx(0.2f));
    CHECK(r.obs[1] == doctest::Approx(-0.1f));
    CHECK(r.reward == doctest::Approx(-std::sqrt(0.8f * 0.8f + 0.1f * 0.1f)));
    r = env.step(PointRobot::Act(-0.5f, 0.25f));
    CHECK(r.obs[0] == doctest::Approx(0.15f));
    CHECK(r.obs[1] == doctest::Approx(-0.075f));
  }

  TEST_CASE("point robot: episodes are truncated at 20 steps and never terminate") {
    PointRobot env(40);
    env.set_task(7);
    env.reset(kNoNoise);
    for (int t = 1; t <= PointRobot::kMaxSteps; ++t) {
      const auto r = env.step(PointRobot::Act(0.3f, 0.9f));
      CHECK_FALSE(r.terminated);
      CHECK(r.truncated == (t == 20));
      CHECK(std::isfinite(r.reward));
    }
    CHECK(env.steps() == 20);
    env.reset(kNoNoise);
    CHECK(env.steps() == 0);
    CHECK(env.position().isZero());
  }

  TEST_CASE("task split: 30 train and 10 eval with eval tasks 2 6 ... 38") {
    std::vector<int> train(30), eval(10);
    REQUIRE(csro::envs::interpolated_split(40, 30, 10, train, eval));
    for (int k = 0; k < 10; ++k) CHECK(eval[k] == 4 * k + 2);
    CHECK(train[0] == 0);
    CHECK(train[1] == 1);
    CHECK(train[2] == 3);
    CHECK(train[29] == 39);
    std::vector<int> bad_train(30), bad_eval(11);
    CHECK_FALSE(csro::envs::interpolated_split(40, 30, 11, bad_train, bad_eval));
  }

  TEST_CASE("registry: finds environments by config name and visits the right type") {
    const auto* info = csro::envs::find_env("point_robot");
    REQUIRE(info != nullptr);
    CHECK(info->obs_dim == 2);
    CHECK(info->act_dim == 2);
    CHECK(info->max_steps == 20);
    CHECK(csro::envs::find_env("point-robot") == nullptr);
    int obs_dim = 0;
    CHECK(csro::envs::visit("point_robot", "none",
                            [&]<class E>(std::type_identity<E>) { obs_dim = E::kObsDim; }));
    CHECK(obs_dim == 2);
    CHECK_FALSE(csro::envs::visit("nope", "none", [&]<class E>(std::type_identity<E>) {}));
    CHECK(csro::envs::known_env_names().find("point_robot") != std::string::npos);
    // one name, several backends: the backend picks the type, an unbuilt pair is refused
    std::string_view backend;
    CHECK(csro::envs::visit("cheetah_vel", "box2d",
                            [&]<class E>(std::type_identity<E>) { backend = E::kBackend; }));
    CHECK(backend == "box2d");
    CHECK_FALSE(csro::envs::visit("point_robot", "box2d", [&]<class E>(std::type_identity<E>) {}));
    CHECK(csro::envs::find_env("cheetah_vel", "none") == nullptr);
    CHECK(csro::envs::known_backends("cheetah_vel").find("\"box2d\"") != std::string::npos);
  }
}
