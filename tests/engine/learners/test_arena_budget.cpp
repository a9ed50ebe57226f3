// Each learner's arena budget at the paper's shapes (configs/<env>.toml, the compiled maxima of
// learners::DimsOf), in the spirit of TFLite Micro's arena-size regression tests: a buffer added
// or grown shows up here, in review, as a changed number. The sizes are what the learners'
// constructors allocate (Arena::measure over the same code), so this also pins that the dry run
// and the real allocation agree (the real one is checked at construction in test_learners.cpp).
#include <map>
#include <set>
#include <string>
#include <type_traits>

#include <doctest/doctest.h>
#include <fmt/format.h>

#include "engine/config/config.hpp"
#include "engine/learners/env_dims.hpp"
#include "engine/learners/registry.hpp"
#include "envs/registry.hpp"

namespace {

// (env, algo) -> arena bytes. Update with the values the failure prints, and say why in the commit.
const std::map<std::string, std::size_t> kBudget = {
    {"point_robot csro", 364142848},
    {"point_robot focal", 364142848},
    {"point_robot offpearl", 276262912},
    {"point_robot corro", 234044864},
    {"cheetah_vel csro", 541635968},
    {"cheetah_vel focal", 541635968},
    {"cheetah_vel offpearl", 453668032},
    {"cheetah_vel corro", 416101568},
    {"hopper_rand_params csro", 535856576},
    {"hopper_rand_params focal", 535856576},
    {"hopper_rand_params offpearl", 447936640},
    {"hopper_rand_params corro", 407209280},
    {"walker_rand_params csro", 564048000},
    {"walker_rand_params focal", 564048000},
    {"walker_rand_params offpearl", 468481408},
    {"walker_rand_params corro", 423585088},
    {"ant_goal csro", 547417408},
    {"ant_goal focal", 547417408},
    {"ant_goal offpearl", 459405312},
    {"ant_goal corro", 424164672},
    {"humanoid_dir csro", 718377152},
    {"humanoid_dir focal", 718377152},
    {"humanoid_dir offpearl", 628941056},
    {"humanoid_dir corro", 678589888},
};

// Checks every registered learner on env E; appends "{key, bytes}" lines to `measured`.
template <class E, class... R>
void check_env(csro::learners::Registrations<R...>, std::string& measured) {
  const auto cfg = csro::config::load_file(std::string(CSRO_SOURCE_DIR) + "/configs/" +
                                           std::string(E::kName) + ".toml");
  using D = typename csro::learners::DimsOf<E>::type;
  auto one = [&]<class Reg>(std::type_identity<Reg>) {
    using Learner = typename Reg::template Learner<D>;
    const std::string key = fmt::format("{} {}", E::kName, Reg::kName);
    const std::size_t bytes = Learner::arena_bytes(Reg::configure(cfg));
    measured += fmt::format("    {{\"{}\", {}}},\n", key, bytes);
    CAPTURE(key);
    const auto it = kBudget.find(key);
    CHECK(it != kBudget.end());
    if (it != kBudget.end()) CHECK(bytes == it->second);
  };
  (one(std::type_identity<R>{}), ...);
}

template <class... E>
void check_envs(csro::envs::TypeList<E...>, std::set<std::string>& seen, std::string& measured) {
  auto one = [&]<class Env>(std::type_identity<Env>) {
    if (seen.insert(std::string(Env::kName)).second)  // one per robot
      check_env<Env>(csro::learners::Registered{}, measured);
  };
  (one(std::type_identity<E>{}), ...);
}

}  // namespace

TEST_SUITE("unit") {
  TEST_CASE("arena budget: every learner at the paper shapes of every env") {
    std::set<std::string> seen;
    std::string measured;
    check_envs(csro::envs::EnvList{}, seen, measured);
    CHECK(seen.size() == 6);
    INFO("measured budgets:\n", measured);
    CHECK(kBudget.size() == 6 * 4);
  }
}
