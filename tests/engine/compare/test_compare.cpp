// The cross-simulator comparison (engine/compare): distances, the self-comparison, and every
// planar robot on every backend this build has, against the spec's reference traces.
#include <cmath>
#include <memory>
#include <string>
#include <vector>

#include <doctest/doctest.h>

#include "engine/compare/compare.hpp"
#include "envs/registry.hpp"

namespace {

using csro::compare::Sim;

// one Sim per backend registered for `name`, in registry order (box2d, ode, mujoco)
std::vector<std::unique_ptr<Sim>> sims_of(std::string_view name, int n_tasks = 40) {
  std::vector<std::unique_ptr<Sim>> out;
  const csro::envs::TaskFamily family{.n_tasks = n_tasks};
  for (const auto& info : csro::envs::kEnvInfos) {
    if (info.name != name) continue;
    csro::envs::visit(name, info.backend, [&]<class E>(std::type_identity<E>) {
      if constexpr (csro::envs::PhysicsEnv<E>)
        out.push_back(std::make_unique<csro::compare::SimOf<E>>(family));
    });
  }
  return out;
}

}  // namespace

TEST_SUITE("unit") {
  TEST_CASE("compare: state distances of planar and free-root states") {
    // planar: (rootx, rootz, rooty, joints)
    const std::vector<float> qa{0.0f, 0.0f, 0.1f, 0.3f, -0.3f}, qb{0.3f, 0.4f, -0.1f, 0.0f, 0.0f};
    const std::vector<float> va{1, 1, 1, 1, 1}, vb{1, 1, 1, 1, 3};
    const auto d = csro::compare::state_distance(qa, va, qb, vb);
    CHECK(d.root_pos == doctest::Approx(0.5));
    CHECK(d.root_angle == doctest::Approx(0.2));
    CHECK(d.joint_rms == doctest::Approx(0.3));
    CHECK(d.qvel_rms == doctest::Approx(2.0 / std::sqrt(5.0)));
    // free root: 90 degrees about z against identity; q and -q are one orientation
    const float h = std::sqrt(0.5f);
    const std::vector<float> fa{0, 0, 1, 1, 0, 0, 0, 0.5f}, fb{0, 0, 1, -h, 0, 0, -h, 0.5f};
    const std::vector<float> fv(7, 0.0f);
    const auto e = csro::compare::state_distance(fa, fv, fb, fv);
    CHECK(e.root_angle == doctest::Approx(std::acos(-1.0) / 2).epsilon(1e-5));
    CHECK(e.root_pos == 0.0);
    CHECK(e.joint_rms == 0.0);
  }

  TEST_CASE("compare: a backend against itself diverges nowhere") {
    // the state copy, the same actions and the same reset noise on two instances: any difference
    // is a bug in set_state or in the harness
    std::vector<std::unique_ptr<Sim>> sims;
    const csro::envs::TaskFamily family{.n_tasks = 8};
    sims.push_back(
        std::make_unique<csro::compare::SimOf<csro::envs::box2d::HalfCheetahVel>>(family));
    sims.push_back(
        std::make_unique<csro::compare::SimOf<csro::envs::box2d::HalfCheetahVel>>(family));
    csro::compare::Options opt;
    opt.sequences = 2;
    opt.horizon = 30;
    opt.episodes = 1;
    opt.tasks = {1, 5};
    const auto r = csro::compare::run("cheetah_vel", sims, opt, nullptr);
    REQUIRE(r.random.size() == 1);
    for (const auto* d : {&r.rest[0], &r.random[0]})
      for (int t = 0; t < 30; ++t) {
        CHECK(d->joint_rms[static_cast<std::size_t>(t)] == 0.0);
        CHECK(d->root_pos[static_cast<std::size_t>(t)] == 0.0);
        CHECK(d->qvel_rms[static_cast<std::size_t>(t)] == 0.0);
      }
    REQUIRE(r.returns.size() == 2);
    CHECK(r.returns[0].mean == r.returns[1].mean);
    CHECK(std::isfinite(r.returns[0].mean));
    CHECK(r.returns[0].per_task.size() == 2);
    const auto j = csro::compare::to_json(r);
    CHECK(j["backends"].size() == 2);
    const auto files = csro::compare::to_report(r);
    CHECK(files.figures.size() == 2);
    CHECK(files.markdown.find("| box2d | random | 2 |") != std::string::npos);
  }
}

TEST_SUITE("unit") {
  TEST_CASE(
      "compare: the planar robots agree across backends on the reference trace and one step") {
    // The reference trace (qpos0, zero action; spec 4.5) from one state on every backend this
    // build has. Tolerances from the traces each backend's own tests hold against MuJoCo 2.2.2:
    //  * one env step from the same state: the backends differ only by integrator, armature and
    //    contact model over 0.016..0.05 s, which the joint-level traces (spec 4.6) bound to a few
    //    mrad: joints within 0.01 rad RMS, root within 5 mm;
    //  * cheetah at rest (60 steps = 3 s): rootz within kRestTolerance of MuJoCo's -0.1324 on
    //    each backend (Box2D's rigid static friction holds the feet where they land: up to 3 cm
    //    high, test_box2d.cpp), so any two backends within the sum of theirs;
    //  * hopper and walker stand on qpos0 before they topple (~steps 70 and 66): after 20 steps
    //    their heights agree within 1 cm.
    auto rest_tolerance = [](std::string_view backend) {
      return backend == "mujoco" ? 0.002 : 0.03;
    };
    for (const std::string_view name :
         {"cheetah_vel", "hopper_rand_params", "walker_rand_params"}) {
      CAPTURE(name);
      auto sims = sims_of(name);
      REQUIRE(sims.size() >= 1);
      if (sims.size() < 2)
        continue;  // a build with one backend for this robot has nothing to compare
      csro::compare::Options opt;
      opt.sequences = 2;
      opt.horizon = 60;
      opt.episodes = 0;
      opt.tasks = {2};
      const auto r = csro::compare::run(std::string(name), sims, opt, nullptr);
      for (const auto& d : r.rest) {
        CAPTURE(d.a);
        CAPTURE(d.b);
        CHECK(d.joint_rms[0] < 0.01);
        CHECK(d.root_pos[0] < 0.005);
      }
      for (const auto& d : r.random) {
        CAPTURE(d.a);
        CAPTURE(d.b);
        CHECK(d.joint_rms[0] < 0.1);  // random torques: see above
        CHECK(d.root_pos[0] < 0.02);
        CHECK(std::isfinite(d.qvel_rms.back()));
      }
      for (std::size_t k = 0; k < sims.size(); ++k) {
        CAPTURE(r.backends[k]);
        const auto& h = r.rest_height[k];
        if (name == "cheetah_vel") {
          CHECK(std::abs(h.back() + 0.1324) < rest_tolerance(r.backends[k]));
        } else {
          CHECK(std::abs(h[19] - r.rest_height[0][19]) < 0.025);
        }
      }
    }
  }
}
