// The Box2D planar robots (envs/box2d): MuJoCo reference traces (environments.md 4.5-4.6),
// observation layout, rewards, termination, task families, reset, determinism and no heap use.
#include <atomic>
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <type_traits>

#include <box2d/box2d.h>
#include <doctest/doctest.h>

#include "engine/core/rng.hpp"
#include "envs/box2d/half_cheetah_vel.hpp"
#include "envs/box2d/hopper_rand_params.hpp"
#include "envs/box2d/walker_rand_params.hpp"
#include "envs/planar/joint_traces.hpp"
#include "tests/support/alloc_counter.hpp"

// Box2D takes all its heap through b2Alloc_Default (libbox2d calls it through the PLT, and it is
// the library's only caller of malloc), which operator new counting cannot see. The test binary
// defines it, so every Box2D allocation in this process is counted here.
namespace {
std::atomic<std::uint64_t> g_box2d_allocations{0};
}
void* b2Alloc_Default(int32 size) {
  g_box2d_allocations.fetch_add(1, std::memory_order_relaxed);
  return std::malloc(static_cast<std::size_t>(size));
}

namespace {

using namespace csro::envs;
using namespace csro::envs::box2d;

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

// One episode of `steps` random actions from (task, seed); hashes every obs and reward bit.
template <class E>
std::uint64_t episode_hash(E& env, int task, std::uint64_t seed, int steps) {
  csro::Rng rng(seed, "box2d-test", 0);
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

template <class State>
State nominal_state(const ModelSpec& m) {
  State q{};
  q[1] = m.bodies[0].origin_z - m.root_z_ref;
  return q;
}

}  // namespace

TEST_SUITE("unit") {
  TEST_CASE("box2d numpy generator reproduces numpy legacy seeding") {
    // spec 1.5: np.random.seed(1234); random_sample() then uniform(-3, 3)
    NumpyRandom rng(1234);
    CHECK(rng.random_sample() == doctest::Approx(0.1915194503788923).epsilon(1e-15));
    CHECK(rng.uniform(-3.0, 3.0) == doctest::Approx(0.7326526262389912).epsilon(1e-15));
    const std::vector<double> grid = linspace(1.0, 3.0, 40);
    CHECK(grid.front() == 1.0);
    CHECK(grid.back() == 3.0);
    CHECK(grid[13] == doctest::Approx(1.0 + 26.0 / 39.0).epsilon(1e-15));
    CHECK(linspace(1.0, 3.0, 1) == std::vector<double>{1.0});
  }

  TEST_CASE("box2d cheetah rests as MuJoCo does") {
    // spec 4.5: MuJoCo settles at rootz -0.1324, rooty 0.0521, x -0.0123 with 2 contacts
    // (bfoot, ffoot). MuJoCo's friction is soft and creeps until the feet carry no tangential
    // load, so its rest pose is the frictionless equilibrium: with friction scaled to 1% ours
    // must land on the same statics (springs, masses, geometry) within 3 mm / 0.004 rad.
    // With full friction Box2D holds the feet where they landed (rigid static friction): the
    // pose is 2 cm higher; accept up to 3 cm.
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
      CHECK(std::abs(qvel[1]) < 0.01f);  // settled (rigid contacts jitter at the 1e-3 m/s level)
      if (friction < 0.1f) {
        CHECK(std::abs(qpos[1] + 0.1324f) < 0.003f);
        CHECK(std::abs(qpos[2] - 0.0521f) < 0.004f);
      } else {
        CHECK(qpos[1] > -0.1324f);
        CHECK(qpos[1] < -0.1324f + 0.03f);
        CHECK(std::abs(qpos[2] - 0.0521f) < 0.03f);
      }
      CHECK(std::abs(qpos[0]) < 0.03f);  // MuJoCo drifts -0.0123
    }
  }

  TEST_CASE("box2d hopper and walker fall as MuJoCo does") {
    // spec 4.5, qpos0 and zero action, no noise. Hopper: MuJoCo's done is abs(rooty) > 0.2 at env
    // step 71 at height 1.195, first floor contact between steps 5 and 10. qpos0 is an unstable
    // balance: the fall grows from whatever asymmetry the contact solver seeds (MuJoCo's soft
    // contact tilts the foot at once, Box2D's rigid one barely), so the step is only loosely
    // comparable; ours falls at ~114. Accept 60..130, the same cause (rooty) and height within
    // 1 cm. Walker: MuJoCo's done at step 66 with rooty -1.05; ours ~70 (height < 0.8 first,
    // rooty -1.0): accept 56..80 and rooty below -0.9.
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
      // healthy() reads the first n entries; pad with zeros
      std::array<float, 9> qpos = nominal_state<std::array<float, 9>>(*c.model), qvel{};
      std::array<float, kMaxJoints> ctrl{};
      robot.set_state({qpos.data(), n}, {qvel.data(), n});
      int done = -1, first_contact = -1;
      for (int t = 1; t <= 300 && done < 0; ++t) {
        robot.step(ctrl);
        robot.get_state({qpos.data(), n}, {qvel.data(), n});
        if (first_contact < 0 && robot.touching_contacts() > 0) first_contact = t;
        if (!c.healthy(qpos, qvel)) done = t;
      }
      CHECK(done >= c.lo);
      CHECK(done <= c.hi);
      if (c.model == &kHopper) {
        CHECK(first_contact >= 5);
        CHECK(first_contact <= 10);
        CHECK(std::abs(qpos[2]) >= 0.2f);
        CHECK(std::abs(qpos[1] - 1.195f) < 0.01f);
      } else {
        CHECK(qpos[2] < -0.9f);
      }
    }
  }

  TEST_CASE("box2d joint responses match MuJoCo with the torso welded") {
    // spec 4.6: q after env steps 1, 2, 5, 10. The armature is exact (rotor) and springs,
    // damping and gears are MuJoCo's, so free swings agree up to the integrator: Box2D's
    // semi-implicit Euler with s sub-steps per env step leads a constant acceleration by a factor
    // 1 + 1/(n s) after n env steps (hopper foot: +25% at step 1, +2.5% at step 10), so allow
    // that plus 5% and 0.002 rad.
    // Box2D limits are hard where MuJoCo's give way: the hopper foot stops at 45 deg (MuJoCo
    // reaches 0.858), the walker foot too (MuJoCo 1.019), and the walker knee, which starts on
    // its limit, cannot flex the few mrad MuJoCo's soft limit allows in step 1, so the walker
    // thigh starts slower (-0.0017 vs -0.0029). Limited entries are checked against the limit.
    constexpr float kFootLimit = 45.0f * 3.14159265f / 180.0f;
    // which entries rest on a hinge limit, per row of kJointTraces
    constexpr std::array<std::array<bool, 4>, kJointTraces.size()> kAtLimit{
        {{}, {}, {}, {false, false, false, true}, {}, {false, false, true, true}}};
    for (std::size_t i = 0; i < kJointTraces.size(); ++i) {
      const JointTrace& r = kJointTraces[i];
      CAPTURE(r.model->name);
      CAPTURE(r.joint);
      const std::array<float, 4> q = joint_response<PlanarRobot>(r);
      for (std::size_t k = 0; k < 4; ++k) {
        CAPTURE(k);
        CAPTURE(q[k]);
        if (kAtLimit[i][k]) {
          CHECK(std::abs(q[k] - kFootLimit) < 0.03f);
        } else {
          const int n = kTraceSteps[k];
          const float lead = 1.0f / static_cast<float>(n * r.model->substeps);
          const bool soft_knee = r.model == &kWalker && r.joint == 0 && k == 0;
          const float tol = soft_knee ? 0.0015f : (lead + 0.05f) * std::abs(r.mujoco[k]) + 0.002f;
          CHECK(std::abs(q[k] - r.mujoco[k]) <= tol);
        }
      }
    }
  }

  TEST_CASE("box2d state round trip and observation layout") {
    HalfCheetahVel cheetah;
    std::array<float, 9> qpos = {0.3f, -0.05f, 0.1f, 0.2f, -0.3f, 0.25f, -0.4f, 0.5f, -0.2f};
    std::array<float, 9> qvel = {1.5f, -0.5f, 0.7f, 2.0f, -3.0f, 1.0f, 4.0f, -2.5f, 0.8f};
    cheetah.robot().set_state(qpos, qvel);
    std::array<float, 9> q{}, v{};
    cheetah.robot().get_state(q, v);
    for (std::size_t i = 0; i < 9; ++i) {
      CHECK(q[i] == doctest::Approx(qpos[i]).epsilon(1e-5).scale(1));
      CHECK(v[i] == doctest::Approx(qvel[i]).epsilon(1e-5).scale(1));
    }
    const HalfCheetahVel::Obs obs = cheetah.observe();
    for (int i = 0; i < 8; ++i) CHECK(obs[i] == q[static_cast<std::size_t>(i + 1)]);
    for (int i = 0; i < 9; ++i) CHECK(obs[8 + i] == v[static_cast<std::size_t>(i)]);
    CHECK(obs[17] == doctest::Approx(0.3f));  // torso origin x
    CHECK(obs[18] == 0.0f);
    CHECK(obs[19] == doctest::Approx(0.65f));  // 0.7 + rootz
    CHECK(cheetah.robot().body(0)->GetPosition().y == doctest::Approx(0.65f));

    // rand-params: qpos[1:] then clip(qvel, -10, 10)
    std::array<float, 6> hq = {0.4f, 1.2f, 0.05f, -0.3f, -0.2f, 0.1f};
    std::array<float, 6> hv = {15.0f, -12.0f, 3.0f, -4.0f, 9.5f, -10.5f};
    const HopperRandParams::Obs hobs = HopperRandParams::observe(hq, hv);
    CHECK(HopperRandParams::kObsDim == 11);
    for (int i = 0; i < 5; ++i) CHECK(hobs[i] == hq[static_cast<std::size_t>(i + 1)]);
    const float clipped[6] = {10.0f, -10.0f, 3.0f, -4.0f, 9.5f, -10.0f};
    for (int i = 0; i < 6; ++i) CHECK(hobs[5 + i] == clipped[i]);
    CHECK(WalkerRandParams::kObsDim == 17);
    CHECK(WalkerRandParams::kTaskParamDim == 28);
    CHECK(HopperRandParams::kTaskParamDim == 16);
  }

  TEST_CASE("box2d rewards follow the reference formulas") {
    csro::Rng rng(5, "box2d-reward", 0);
    UniformSource noise{&rng, draw_uniform};
    {
      HalfCheetahVel env;
      env.set_task(7);
      env.reset(noise);
      for (int t = 0; t < 5; ++t) env.step(random_action<HalfCheetahVel>(rng));
      const float x_before = env.robot().root_x();
      HalfCheetahVel::Act a;
      a << 1.5f, -0.3f, 0.2f, -2.0f, 0.7f, 0.0f;  // out-of-box entries clip to +-1
      const auto r = env.step(a);
      const double v = (static_cast<double>(env.robot().root_x()) - x_before) / 0.05;
      const double ctrl = 1.0 + 0.09 + 0.04 + 1.0 + 0.49;
      const double expected = -std::abs(v - env.target_velocity()) - 0.05 * ctrl;
      CHECK(r.reward == doctest::Approx(expected).epsilon(1e-5));
      CHECK(env.target_velocity() == doctest::Approx(1.0 + 14.0 / 39.0));
      CHECK_FALSE(r.terminated);
    }
    {
      HopperRandParams env;
      env.set_task(2);
      env.reset(noise);
      const float x_before = env.robot().root_x();
      HopperRandParams::Act a;
      a << 0.5f, -1.2f, 0.1f;
      const auto r = env.step(a);
      const double expected = (static_cast<double>(env.robot().root_x()) - x_before) / 0.016 + 1.0 -
                              1e-3 * (0.25 + 1.0 + 0.01);
      CHECK(r.reward == doctest::Approx(expected).epsilon(1e-5));
    }
  }

  TEST_CASE("box2d termination rules") {
    using S6 = std::array<float, 6>;
    using S9 = std::array<float, 9>;
    const S6 v6{};
    S6 q = {0.0f, 1.25f, 0.0f, 0.0f, 0.0f, 0.0f};
    CHECK(HopperSpec::healthy(q, v6));
    S6 x = q;
    x[0] = 500.0f;  // rootx is not bounded
    CHECK(HopperSpec::healthy(x, v6));
    for (auto [i, value] : {std::pair{1, 0.69f}, {2, 0.21f}, {2, -0.21f}, {3, 100.0f}, {4, NAN}}) {
      S6 bad = q;
      bad[static_cast<std::size_t>(i)] = value;
      CAPTURE(i);
      CHECK_FALSE(HopperSpec::healthy(bad, v6));
    }
    S6 fast{};
    fast[5] = -100.0f;
    CHECK_FALSE(HopperSpec::healthy(q, fast));
    fast[5] = -99.0f;
    CHECK(HopperSpec::healthy(q, fast));

    S9 w = {0.0f, 1.25f, 0.0f, 0, 0, 0, 0, 0, 0};
    const S9 v9{};
    CHECK(WalkerSpec::healthy(w, v9));
    for (auto [i, value] : {std::pair{1, 0.79f}, {1, 2.01f}, {2, 1.01f}, {2, -1.01f}, {1, NAN}}) {
      S9 bad = w;
      bad[static_cast<std::size_t>(i)] = value;
      CAPTURE(i);
      CHECK_FALSE(WalkerSpec::healthy(bad, v9));
    }
    S9 wild = w;
    wild[3] = 150.0f;  // no state bound on the walker
    CHECK(WalkerSpec::healthy(wild, S9{1e3f}));

    // at the env: zero action ends the hopper and walker by a fall, the cheetah by the limit
    csro::Rng rng(3, "box2d-done", 0);
    UniformSource noise{&rng, draw_uniform};
    auto run = [&](auto& env) {
      using E = std::remove_reference_t<decltype(env)>;
      env.reset(noise);
      for (int t = 1;; ++t) {
        const auto r = env.step(E::Act::Zero());
        if (r.terminated || r.truncated) return std::pair{t, r.terminated};
      }
    };
    HopperRandParams hopper;
    WalkerRandParams walker;
    HalfCheetahVel cheetah;
    const auto [th, hop_fell] = run(hopper);
    const auto [tw, walk_fell] = run(walker);
    const auto [tc, cheetah_fell] = run(cheetah);
    CHECK(hop_fell);
    CHECK(th < 200);
    CHECK(walk_fell);
    CHECK(tw < 200);
    CHECK_FALSE(cheetah_fell);
    CHECK(tc == 200);
    CHECK(cheetah.steps() == 200);
  }

  TEST_CASE("box2d task families") {
    // cheetah: the grid linspace(1, 3, n) by default
    const HalfCheetahVel grid(TaskFamily{.n_tasks = 40});
    REQUIRE(grid.task_count() == 40);
    for (int k = 0; k < 40; ++k)
      CHECK(grid.task_params(k)[0] == static_cast<float>(1.0 + 2.0 * k / 39.0));
    // randomize: U(1, 3) from numpy's generator, deterministic in the seed
    const HalfCheetahVel r1(TaskFamily{.n_tasks = 30, .randomize = true, .seed = 1337});
    const HalfCheetahVel r2(TaskFamily{.n_tasks = 30, .randomize = true, .seed = 1337});
    const HalfCheetahVel r3(TaskFamily{.n_tasks = 30, .randomize = true, .seed = 1338});
    int differ = 0;
    for (int k = 0; k < 30; ++k) {
      CHECK(r1.task_params(k)[0] == r2.task_params(k)[0]);
      CHECK(r1.task_params(k)[0] >= 1.0f);
      CHECK(r1.task_params(k)[0] < 3.0f);
      differ += r1.task_params(k)[0] != r3.task_params(k)[0];
    }
    CHECK(differ == 30);
    NumpyRandom np(1337);
    CHECK(r1.task_params(0)[0] == static_cast<float>(np.uniform(1.0, 3.0)));

    // rand-params: deterministic, within the multiplier ranges, applied to the bodies
    const HopperRandParams h1(TaskFamily{.n_tasks = 40, .seed = 1234});
    const HopperRandParams h2(TaskFamily{.n_tasks = 40, .seed = 1234});
    const HopperRandParams h3(TaskFamily{.n_tasks = 40, .seed = 99});
    const float lo15 = static_cast<float>(std::pow(1.5, -3.0)),
                hi15 = static_cast<float>(std::pow(1.5, 3.0));
    const float lo13 = static_cast<float>(std::pow(1.3, -3.0)),
                hi13 = static_cast<float>(std::pow(1.3, 3.0));
    bool any_differ = false;
    for (int t = 0; t < 40; ++t) {
      const auto p = h1.task_params(t), q = h2.task_params(t), o = h3.task_params(t);
      REQUIRE(p.size() == 16);
      for (std::size_t i = 0; i < p.size(); ++i) {
        CHECK(p[i] == q[i]);
        any_differ = any_differ || p[i] != o[i];
        const bool damping = i >= 8 && i < 11;  // mass[4], inertia[4], damping[3], friction[5]
        CHECK(p[i] >= (damping ? lo13 : lo15));
        CHECK(p[i] <= (damping ? hi13 : hi15));
      }
    }
    CHECK(any_differ);
    // numpy seed 1234: the first draw scales the world's mass (unused), the second the torso's
    CHECK(h1.task_params(0)[0] == doctest::Approx(std::pow(1.5, 0.7326526262389912)).epsilon(1e-6));

    WalkerRandParams walker(TaskFamily{.n_tasks = 10, .seed = 1234});
    for (int t : {0, 9}) {
      walker.set_task(t);
      const PhysicsScale& s = walker.task_scale(t);
      for (int b = 0; b < kWalker.body_count; ++b) {
        const auto u = static_cast<std::size_t>(b);
        CAPTURE(b);
        CHECK(walker.robot().body(b)->GetMass() ==
              doctest::Approx(kWalker.bodies[u].mass * s.mass[u]));
      }
      CHECK(walker.task_params(t)[0] == s.mass[0]);
    }
  }

  TEST_CASE("box2d contacts use the max friction rule") {
    // the hopper foot (mu 2.0) on the floor (mu 1.0): max = 2 (Box2D would mix sqrt = 1.41);
    // a task scaling the floor by 3 makes it 3
    HopperRandParams env;
    for (const float floor_scale : {1.0f, 3.0f}) {
      PhysicsScale s = PhysicsScale::nominal();
      s.friction[0] = floor_scale;
      env.robot().set_scale(s);
      const HopperRandParams::State q = HopperRandParams::nominal(), v{};
      env.robot().set_state(q, v);
      std::array<float, 3> ctrl{};
      for (int t = 0; t < 12; ++t) env.robot().step(ctrl);
      int floor_contacts = 0;
      for (const b2Contact* c = env.robot().world().GetContactList(); c; c = c->GetNext()) {
        if (!c->IsTouching()) continue;
        ++floor_contacts;
        CHECK(c->GetFriction() == doctest::Approx(std::max(2.0f, floor_scale)));
      }
      CHECK(floor_contacts >= 1);
    }
  }

  TEST_CASE("box2d reset restores the snapshot and forgets earlier episodes") {
    csro::Rng a(21, "box2d-reset", 0), b(21, "box2d-reset", 0);
    UniformSource na{&a, draw_uniform}, nb{&b, draw_uniform};
    WalkerRandParams fresh, used;
    csro::Rng rng(8, "box2d-mess", 0);
    used.set_task(3);
    for (int t = 0; t < 120; ++t) used.step(random_action<WalkerRandParams>(rng));
    fresh.set_task(3);
    used.set_task(3);
    const auto o1 = fresh.reset(na), o2 = used.reset(nb);
    CHECK(std::memcmp(o1.data(), o2.data(), sizeof(float) * WalkerRandParams::kObsDim) == 0);
    CHECK(used.steps() == 0);

    // and the whole next episode is the same bits, for every robot
    HalfCheetahVel c1, c2;
    HopperRandParams h1, h2;
    WalkerRandParams w1, w2;
    for (int k = 0; k < 4; ++k) {
      episode_hash(c2, k, 100 + k, 150);
      episode_hash(h2, k, 100 + k, 150);
      episode_hash(w2, k, 100 + k, 150);
    }
    CHECK(episode_hash(c1, 5, 7, 200) == episode_hash(c2, 5, 7, 200));
    CHECK(episode_hash(h1, 5, 7, 200) == episode_hash(h2, 5, 7, 200));
    CHECK(episode_hash(w1, 5, 7, 200) == episode_hash(w2, 5, 7, 200));
  }

  TEST_CASE("box2d 1000-step rollouts are deterministic") {
    auto rollout = [](auto env, std::uint64_t seed) {
      using E = decltype(env);
      csro::Rng rng(seed, "box2d-rollout", 0);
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
    CHECK(rollout(HalfCheetahVel{}, 1) == rollout(HalfCheetahVel{}, 1));
    CHECK(rollout(HalfCheetahVel{}, 1) != rollout(HalfCheetahVel{}, 2));
    CHECK(rollout(HopperRandParams{}, 1) == rollout(HopperRandParams{}, 1));
    CHECK(rollout(WalkerRandParams{}, 1) == rollout(WalkerRandParams{}, 1));
  }

  TEST_CASE("box2d set_task reset and step allocate nothing") {
    const std::uint64_t before = g_box2d_allocations.load();
    HalfCheetahVel cheetah;
    HopperRandParams hopper;
    WalkerRandParams walker;
    REQUIRE(g_box2d_allocations.load() > before);  // the counter sees Box2D's heap

    csro::Rng rng(4, "box2d-alloc", 0);
    UniformSource noise{&rng, draw_uniform};
    auto churn = [&](auto& env) {
      using E = std::remove_reference_t<decltype(env)>;
      for (int ep = 0; ep < 12; ++ep) {
        env.set_task(ep % env.task_count());
        env.reset(noise);
        for (int t = 0; t < E::kMaxSteps; ++t) {
          // bang-bang half the time: falls, flips, limit hits and many contacts
          typename E::Act a = random_action<E>(rng);
          if (ep % 2) a = a.cwiseSign();
          const auto r = env.step(a);
          if (r.terminated) break;
        }
      }
    };
    const std::uint64_t box2d_before = g_box2d_allocations.load();
    csro::test::AllocationCount count;
    churn(cheetah);
    churn(hopper);
    churn(walker);
    CHECK(count.delta() == 0);
    CHECK(g_box2d_allocations.load() - box2d_before == 0);
  }
}
