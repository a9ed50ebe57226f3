// The planar robots on ODE (envs/ode/planar_robot, envs/ode/planar_envs): MuJoCo reference traces
// (environments.md 4.5-4.6), hinge signs, state round trip, observation layout, task tables
// shared with Box2D, determinism and no heap use (operator new and ODE's own allocator).
#include <atomic>
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <type_traits>

#include <doctest/doctest.h>
#include <ode/ode.h>

#include "engine/core/rng.hpp"
#include "envs/box2d/half_cheetah_vel.hpp"
#include "envs/box2d/hopper_rand_params.hpp"
#include "envs/box2d/walker_rand_params.hpp"
#include "envs/ode/planar_envs.hpp"
#include "envs/planar/joint_traces.hpp"
#include "tests/support/alloc_counter.hpp"

namespace {

using namespace csro::envs;
using ode::PlanarRobot;
using ode::RobotOptions;

float draw_uniform(void* state) {
  return static_cast<csro::Rng*>(state)->uniform();
}

template <class E>
typename E::Act random_action(csro::Rng& rng) {
  typename E::Act a;
  for (int i = 0; i < E::kActDim; ++i) a[i] = rng.uniform(-1.0f, 1.0f);
  return a;
}

struct Hash {
  std::uint64_t h = 0xcbf29ce484222325ull;
  void mix(const void* p, std::size_t n) {
    const auto* b = static_cast<const unsigned char*>(p);
    for (std::size_t i = 0; i < n; ++i) h = (h ^ b[i]) * 0x100000001b3ull;
  }
};

template <class E>
std::uint64_t episode_hash(E& env, int task, std::uint64_t seed, int steps) {
  csro::Rng rng(seed, "ode-planar-test", 0);
  UniformSource noise{&rng, draw_uniform};
  env.set_task(task);
  Hash h;
  const auto obs = env.reset(noise);
  h.mix(obs.data(), sizeof(float) * E::kObsDim);
  for (int t = 0; t < steps; ++t) {
    const auto r = env.step(random_action<E>(rng));
    h.mix(r.obs.data(), sizeof(float) * E::kObsDim);
    h.mix(&r.reward, sizeof r.reward);
  }
  return h.h;
}

std::array<float, kMaxDofs> nominal_state(const ModelSpec& m) {
  std::array<float, kMaxDofs> q{};
  q[1] = m.bodies[0].origin_z - m.root_z_ref;
  return q;
}

// ODE's heap (dAlloc/dRealloc) counted through its own allocator hooks, which operator new
// counting cannot see; malloc/free underneath, so blocks from before the hooks free fine.
std::atomic<std::uint64_t> g_ode_allocations{0};
void* counted_alloc(dsizeint size) {
  g_ode_allocations.fetch_add(1, std::memory_order_relaxed);
  return std::malloc(size);
}
void* counted_realloc(void* p, dsizeint, dsizeint size) {
  g_ode_allocations.fetch_add(1, std::memory_order_relaxed);
  return std::realloc(p, size);
}
void plain_free(void* p, dsizeint) {
  std::free(p);
}

}  // namespace

TEST_SUITE("unit") {
  TEST_CASE("ode planar cheetah rests as MuJoCo does") {
    // spec 4.5: MuJoCo settles at rootz -0.1324, rooty 0.0521, x -0.0123 with 2 contacts. Its
    // soft friction creeps until the feet carry no tangential load, so its rest pose is the
    // frictionless equilibrium: with friction x0.01 ours lands on it (measured -0.1323 / 0.0524,
    // the contact softness sets the ~4 mm penetration): 3 mm / 0.004 rad. With full friction
    // ODE's pyramid holds the feet where they land: 2.4 cm higher (-0.1081 / 0.0377), as Box2D.
    for (const float friction : {0.01f, 1.0f}) {
      CAPTURE(friction);
      PlanarRobot robot(kCheetah);
      PhysicsScale scale = PhysicsScale::nominal();
      scale.friction.fill(friction);
      robot.set_scale(scale);
      std::array<float, 9> qpos{}, qvel{}, ctrl{};
      robot.set_state(qpos, qvel);
      for (int t = 0; t < 60; ++t) robot.step(ctrl);  // 3 s
      robot.get_state(qpos, qvel);
      CHECK(robot.touching_contacts() == 2);
      CHECK(std::abs(qvel[1]) < 0.01f);
      if (friction < 0.1f) {
        CHECK(std::abs(qpos[1] + 0.1324f) < 0.003f);
        CHECK(std::abs(qpos[2] - 0.0521f) < 0.004f);
      } else {
        CHECK(qpos[1] > -0.1324f);
        CHECK(qpos[1] < -0.1324f + 0.03f);
        CHECK(std::abs(qpos[2] - 0.0521f) < 0.03f);
      }
      CHECK(std::abs(qpos[0]) < 0.03f);      // MuJoCo drifts -0.0123
      CHECK(robot.max_joint_gap() < 1e-3f);  // the hinges hold
    }
  }

  TEST_CASE("ode planar hopper and walker fall as MuJoCo does") {
    // spec 4.5, qpos0, zero action, no noise. Hopper: MuJoCo's done (|rooty| > 0.2) at env step
    // 71, height 1.195, first floor contact in steps 5-10; ours (measured) 92 at 1.198, contact
    // at step 6. qpos0 is an unstable balance seeded by the contact solver (Box2D: 114), so
    // accept 60..130 with the same cause and height within 1 cm. Walker: MuJoCo's done at 66
    // with rooty -1.05; ours 62 (height 0.798 first, rooty -0.93): accept 56..80, rooty < -0.85.
    struct Case {
      const ModelSpec* model;
      bool (*healthy)(const std::array<float, 9>&, const std::array<float, 9>&);
      int lo, hi;
    };
    const Case cases[] = {{&kHopper, &HopperSpec::healthy<std::array<float, 9>>, 60, 130},
                          {&kWalker, &WalkerSpec::healthy<std::array<float, 9>>, 56, 80}};
    for (const Case& c : cases) {
      CAPTURE(c.model->name);
      PlanarRobot robot(*c.model);
      const auto n = static_cast<std::size_t>(c.model->dof_count());
      std::array<float, 9> qpos{}, qvel{};
      qpos[1] = c.model->bodies[0].origin_z;
      std::array<float, kMaxJoints> ctrl{};
      const std::span<const float> u(ctrl.data(), static_cast<std::size_t>(c.model->joint_count()));
      robot.set_state({qpos.data(), n}, {qvel.data(), n});
      int done = -1, first_contact = -1;
      for (int t = 1; t <= 300 && done < 0; ++t) {
        robot.step(u);
        robot.get_state({qpos.data(), n}, {qvel.data(), n});
        if (first_contact < 0 && robot.touching_contacts() > 0) first_contact = t;
        if (!c.healthy(qpos, qvel)) done = t;
      }
      CAPTURE(done);
      CHECK(done >= c.lo);
      CHECK(done <= c.hi);
      if (c.model == &kHopper) {
        CHECK(first_contact >= 5);
        CHECK(first_contact <= 10);
        CHECK(std::abs(qpos[2]) >= 0.2f);
        CHECK(std::abs(qpos[1] - 1.195f) < 0.01f);
      } else {
        CHECK(qpos[2] < -0.85f);
      }
      CHECK(robot.max_joint_gap() < 1e-3f);
    }
  }

  TEST_CASE("ode planar joint responses match MuJoCo with the torso welded") {
    // spec 4.6: q after env steps 1, 2, 5, 10. Armature is lumped into the child (spec 7.3 B),
    // which adds it to the child's absolute rotation too: the free swings are within 25% of
    // MuJoCo (cheetah step 10 at -19% / -21%, as Box2D's lumped option), except the hopper foot
    // (armature 1 against a foot of I 0.10: the leg's reaction is under-resisted), within 50%.
    // Limit-bound entries: stops are soft (spec 7.4 recipe, MuJoCo's transient): the hopper foot
    // rests past 45 deg as MuJoCo's does (0.841 vs 0.858, within 0.03); the walker foot overruns
    // further and longer (1.100 / 1.070 vs 1.019 / 0.816): check it is past the stop but held.
    constexpr float kFootLimit = 45.0f * 3.14159265f / 180.0f;
    // per row of kJointTraces: which entries rest on a hinge limit, and the relative tolerance
    constexpr std::array<std::array<bool, 4>, kJointTraces.size()> kAtLimit{
        {{}, {}, {}, {false, false, false, true}, {}, {false, false, true, true}}};
    constexpr std::array<float, kJointTraces.size()> kRel{0.25f, 0.25f, 0.25f, 0.5f, 0.25f, 0.25f};
    for (std::size_t i = 0; i < kJointTraces.size(); ++i) {
      const JointTrace& r = kJointTraces[i];
      CAPTURE(r.model->name);
      CAPTURE(r.joint);
      const std::array<float, 4> q = joint_response<PlanarRobot>(r);
      for (std::size_t k = 0; k < 4; ++k) {
        CAPTURE(k);
        CAPTURE(q[k]);
        if (kAtLimit[i][k] && r.model == &kHopper) {
          CHECK(std::abs(q[k] - r.mujoco[k]) < 0.03f);
        } else if (kAtLimit[i][k]) {
          CHECK(q[k] > kFootLimit);
          CHECK(q[k] < 1.15f);
        } else {
          CHECK(std::abs(q[k] - r.mujoco[k]) <= kRel[i] * std::abs(r.mujoco[k]) + 0.002f);
        }
      }
    }
  }

  TEST_CASE("ode planar hinge signs follow spec 7.1") {
    // rotate a child by q about its MuJoCo axis: ODE's hinge angle is sigma q (sigma = -axis_y),
    // the child's world angle is sigma q, and get_state reads q back
    for (const ModelSpec* m : {&kCheetah, &kHopper}) {
      CAPTURE(m->name);
      RobotOptions opt;
      opt.contacts = false;
      PlanarRobot robot(*m, opt);
      const auto n = static_cast<std::size_t>(m->dof_count());
      std::array<float, kMaxDofs> qpos = nominal_state(*m), qvel{}, q{}, v{};
      qpos[3] = 0.1f;  // the first hinge
      robot.set_state({qpos.data(), n}, {qvel.data(), n});
      const float sigma = -m->bodies[1].axis_y;
      CHECK(dJointGetHingeAngle(robot.hinge(0)) == doctest::Approx(sigma * 0.1f).epsilon(1e-6));
      const dReal* quat = dBodyGetQuaternion(robot.body(1));
      CHECK(2.0 * std::atan2(quat[3], quat[0]) == doctest::Approx(sigma * 0.1f).epsilon(1e-6));
      robot.get_state({q.data(), n}, {v.data(), n});
      CHECK(q[3] == doctest::Approx(0.1f).epsilon(1e-6));
      // a positive ctrl on the hinge drives q up in MuJoCo's sign (from rest, springs at 0)
      std::array<float, kMaxJoints> ctrl{};
      ctrl[0] = 1.0f;
      robot.set_state({nominal_state(*m).data(), n}, {qvel.data(), n});
      robot.step({ctrl.data(), static_cast<std::size_t>(m->joint_count())});
      robot.get_state({q.data(), n}, {v.data(), n});
      CHECK(v[3] > 0.0f);
    }
  }

  TEST_CASE("ode planar state round trip and observation layout") {
    ode::HalfCheetahVel cheetah;
    std::array<float, 9> qpos = {0.3f, -0.05f, 0.1f, 0.2f, -0.3f, 0.25f, -0.4f, 0.5f, -0.2f};
    std::array<float, 9> qvel = {1.5f, -0.5f, 0.7f, 2.0f, -3.0f, 1.0f, 4.0f, -2.5f, 0.8f};
    cheetah.set_state(qpos, qvel);
    std::array<float, 9> q{}, v{};
    cheetah.get_state(q, v);
    for (std::size_t i = 0; i < 9; ++i) {
      CHECK(q[i] == doctest::Approx(qpos[i]).epsilon(1e-5).scale(1));
      CHECK(v[i] == doctest::Approx(qvel[i]).epsilon(1e-5).scale(1));
    }
    const ode::HalfCheetahVel::Obs obs = cheetah.observe();
    for (int i = 0; i < 8; ++i) CHECK(obs[i] == q[static_cast<std::size_t>(i + 1)]);
    for (int i = 0; i < 9; ++i) CHECK(obs[8 + i] == v[static_cast<std::size_t>(i)]);
    CHECK(obs[17] == doctest::Approx(0.3f));
    CHECK(obs[18] == 0.0f);
    CHECK(obs[19] == doctest::Approx(0.65f));
    CHECK(cheetah.robot().root_x() == doctest::Approx(0.3f));
    // the torso COM sits at the frame origin plus the rotated COM offset (rooty 0.1 = angle -0.1)
    const dReal* com = dBodyGetPosition(cheetah.robot().body(0));
    const double th = -0.1, cx = 0.1524, cz = 0.0254;
    CHECK(com[0] == doctest::Approx(0.3 + std::cos(th) * cx - std::sin(th) * cz).epsilon(1e-6));
    CHECK(com[1] == doctest::Approx(0.65 + std::sin(th) * cx + std::cos(th) * cz).epsilon(1e-6));
    CHECK(com[2] == 0.0);

    // a flip past pi keeps rooty continuous (MuJoCo's hinge is unbounded)
    qpos = {0, 0.5f, 3.0f, 0, 0, 0, 0, 0, 0};
    qvel = {0, 0, 10.0f, 0, 0, 0, 0, 0, 0};
    cheetah.set_state(qpos, qvel);
    std::array<float, 6> zero{};
    cheetah.robot().step(zero);
    cheetah.get_state(q, v);
    CHECK(q[2] > 3.2f);  // 3 + ~0.5 rad: not wrapped to -pi

    // rand-params: qpos[1:] then clip(qvel, -10, 10), sizes as on Box2D
    ode::HopperRandParams hopper;
    std::array<float, 6> hq = {0.4f, 1.2f, 0.05f, -0.3f, -0.2f, 0.1f};
    std::array<float, 6> hv = {15.0f, -12.0f, 3.0f, -4.0f, 9.5f, -10.5f};
    hopper.set_state(hq, hv);
    std::array<float, 6> rq{}, rv{};
    hopper.get_state(rq, rv);
    for (std::size_t i = 0; i < 6; ++i) {
      CHECK(rq[i] == doctest::Approx(hq[i]).epsilon(1e-5).scale(1));
      CHECK(rv[i] == doctest::Approx(hv[i]).epsilon(1e-5).scale(1));
    }
    const auto hobs = ode::HopperRandParams::observe(hq, hv);
    const float clipped[6] = {10.0f, -10.0f, 3.0f, -4.0f, 9.5f, -10.0f};
    for (int i = 0; i < 5; ++i) CHECK(hobs[i] == hq[static_cast<std::size_t>(i + 1)]);
    for (int i = 0; i < 6; ++i) CHECK(hobs[5 + i] == clipped[i]);
    static_assert(ode::HopperRandParams::kObsDim == box2d::HopperRandParams::kObsDim);
    static_assert(ode::WalkerRandParams::kTaskParamDim == 28 &&
                  ode::HopperRandParams::kTaskParamDim == 16);
    static_assert(ode::HalfCheetahVel::kBackend == "ode" &&
                  box2d::HalfCheetahVel::kBackend == "box2d");
  }

  TEST_CASE("ode planar task tables equal the Box2D ones") {
    const TaskFamily families[] = {TaskFamily{},
                                   TaskFamily{.n_tasks = 30, .randomize = true, .seed = 1337},
                                   TaskFamily{.n_tasks = 7, .seed = 99}};
    for (const TaskFamily& f : families) {
      CAPTURE(f.n_tasks);
      auto same = [&](const auto& a, const auto& b) {
        REQUIRE(a.task_count() == b.task_count());
        int equal = 0;
        for (int t = 0; t < a.task_count(); ++t) {
          const auto p = a.task_params(t), q = b.task_params(t);
          REQUIRE(p.size() == q.size());
          equal += std::memcmp(p.data(), q.data(), p.size_bytes()) == 0;
        }
        CHECK(equal == a.task_count());
      };
      same(ode::HalfCheetahVel(f), box2d::HalfCheetahVel(f));
      same(ode::HopperRandParams(f), box2d::HopperRandParams(f));
      same(ode::WalkerRandParams(f), box2d::WalkerRandParams(f));
    }
  }

  TEST_CASE("ode planar rewards and the max friction rule") {
    csro::Rng rng(5, "ode-planar-reward", 0);
    UniformSource noise{&rng, draw_uniform};
    {
      ode::HalfCheetahVel env;
      env.set_task(7);
      env.reset(noise);
      for (int t = 0; t < 5; ++t) env.step(random_action<ode::HalfCheetahVel>(rng));
      const float x_before = env.robot().root_x();
      ode::HalfCheetahVel::Act a;
      a << 1.5f, -0.3f, 0.2f, -2.0f, 0.7f, 0.0f;
      const auto r = env.step(a);
      const double v = (static_cast<double>(env.robot().root_x()) - x_before) / 0.05;
      const double expected =
          -std::abs(v - env.target_velocity()) - 0.05 * (1.0 + 0.09 + 0.04 + 1.0 + 0.49);
      CHECK(r.reward == doctest::Approx(expected).epsilon(1e-5));
      CHECK_FALSE(r.terminated);
    }
    // the hopper foot (mu 2.0) on the floor (mu 1.0): max = 2; a floor scaled by 3 makes it 3
    ode::HopperRandParams env;
    for (const float floor_scale : {1.0f, 3.0f}) {
      PhysicsScale s = PhysicsScale::nominal();
      s.friction[0] = floor_scale;
      env.robot().set_scale(s);
      env.set_state(ode::HopperRandParams::nominal(), ode::HopperRandParams::State{});
      std::array<float, 3> ctrl{};
      for (int t = 0; t < 12; ++t) env.robot().step(ctrl);
      const int n = env.robot().touching_contacts();
      CHECK(n >= 1);
      for (int k = 0; k < n; ++k)
        CHECK(env.robot().contact_friction(k) == doctest::Approx(std::max(2.0f, floor_scale)));
    }
  }

  TEST_CASE("ode planar reset forgets earlier episodes and rollouts are deterministic") {
    ode::HalfCheetahVel c1, c2;
    ode::HopperRandParams h1, h2;
    ode::WalkerRandParams w1, w2;
    for (int k = 0; k < 3; ++k) {
      episode_hash(c2, k, 100 + k, 100);
      episode_hash(h2, k, 100 + k, 100);
      episode_hash(w2, k, 100 + k, 100);
    }
    CHECK(episode_hash(c1, 5, 7, 150) == episode_hash(c2, 5, 7, 150));
    CHECK(episode_hash(h1, 5, 7, 150) == episode_hash(h2, 5, 7, 150));
    CHECK(episode_hash(w1, 5, 7, 150) == episode_hash(w2, 5, 7, 150));

    auto rollout = [](auto& env, std::uint64_t seed) {
      using E = std::remove_reference_t<decltype(env)>;
      csro::Rng rng(seed, "ode-planar-rollout", 0);
      UniformSource noise{&rng, draw_uniform};
      Hash h;
      bool finite = true;
      env.set_task(1);
      env.reset(noise);
      for (int t = 0; t < 1000; ++t) {
        const auto r = env.step(random_action<E>(rng));
        h.mix(r.obs.data(), sizeof(float) * E::kObsDim);
        h.mix(&r.reward, sizeof r.reward);
        finite = finite && r.obs.allFinite() && std::isfinite(r.reward);
        if (r.terminated || r.truncated) env.reset(noise);
      }
      CHECK(finite);
      return h.h;
    };
    const std::uint64_t c = rollout(c1, 1);
    CHECK(c == rollout(c2, 1));
    CHECK(c != rollout(c2, 2));
    CHECK(rollout(h1, 1) == rollout(h2, 1));
    CHECK(rollout(w1, 1) == rollout(w2, 1));
  }

  TEST_CASE("ode planar set_task reset and step allocate nothing") {
    dAllocFunction* old_alloc = dGetAllocHandler();
    dReallocFunction* old_realloc = dGetReallocHandler();
    dFreeFunction* old_free = dGetFreeHandler();
    dSetAllocHandler(counted_alloc);
    dSetReallocHandler(counted_realloc);
    dSetFreeHandler(plain_free);
    const std::uint64_t before = g_ode_allocations.load();
    {
      ode::HalfCheetahVel cheetah;
      ode::HopperRandParams hopper;
      ode::WalkerRandParams walker;
      REQUIRE(g_ode_allocations.load() > before);  // the hooks see ODE's heap

      csro::Rng rng(4, "ode-planar-alloc", 0);
      UniformSource noise{&rng, draw_uniform};
      auto churn = [&](auto& env) {
        using E = std::remove_reference_t<decltype(env)>;
        for (int ep = 0; ep < 8; ++ep) {
          env.set_task(ep % env.task_count());
          env.reset(noise);
          for (int t = 0; t < E::kMaxSteps; ++t) {
            // bang-bang half the time: falls, flips, limit hits and many contacts
            typename E::Act a = random_action<E>(rng);
            if (ep % 2) a = a.cwiseSign();
            if (env.step(a).terminated) break;
          }
        }
      };
      const std::uint64_t ode_before = g_ode_allocations.load();
      csro::test::AllocationCount count;
      churn(cheetah);
      churn(hopper);
      churn(walker);
      CHECK(count.delta() == 0);
      CHECK(g_ode_allocations.load() - ode_before == 0);
    }
    dSetAllocHandler(old_alloc);
    dSetReallocHandler(old_realloc);
    dSetFreeHandler(old_free);
  }
}
