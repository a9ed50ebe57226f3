// The MuJoCo 2.2.2 reference backend (envs/mujoco): models against the spec's numbers
// (environments.md 3), the reference traces measured on MuJoCo 2.2.2 (4.5, 4.6), observation
// layout, rewards, task families shared with the other backends, determinism and no heap use.
#if CSRO_HAVE_MUJOCO

#include <atomic>
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <fstream>
#include <numbers>
#include <sstream>
#include <string>

#include <doctest/doctest.h>

#include "engine/core/error.hpp"
#include "engine/core/rng.hpp"
#include "envs/box2d/half_cheetah_vel.hpp"
#include "envs/box2d/hopper_rand_params.hpp"
#include "envs/box2d/walker_rand_params.hpp"
#include "envs/common/goal_tasks.hpp"
#include "envs/mujoco/envs.hpp"
#include "envs/mujoco/models.hpp"
#include "tests/support/alloc_counter.hpp"

namespace {

using namespace csro::envs;
namespace mj = csro::envs::mujoco;

float draw_uniform(void* state) {
  return static_cast<csro::Rng*>(state)->uniform();
}

// MuJoCo allocates through mju_malloc, which operator new counting cannot see; while installed
// this hook counts it (mju_free's default free() releases what std::malloc returned).
std::atomic<std::uint64_t> g_mj_allocations{0};
void* counting_malloc(std::size_t size) {
  g_mj_allocations.fetch_add(1, std::memory_order_relaxed);
  return std::malloc(size);
}

template <class E>
typename E::Act random_action(csro::Rng& rng) {
  typename E::Act a;
  for (int i = 0; i < E::kActDim; ++i) a[i] = rng.uniform(-1.0f, 1.0f);
  return a;
}

// FNV-1a over obs and reward bits of 5 episodes x 200 random-action steps (1000 steps).
template <class E>
std::uint64_t rollout_hash(E& env, std::uint64_t seed) {
  csro::Rng rng(seed, "mujoco-test", 0);
  UniformSource noise{&rng, draw_uniform};
  std::uint64_t h = 0xcbf29ce484222325ull;
  auto mix = [&](const void* p, std::size_t n) {
    const auto* b = static_cast<const unsigned char*>(p);
    for (std::size_t i = 0; i < n; ++i) h = (h ^ b[i]) * 0x100000001b3ull;
  };
  for (int ep = 0; ep < 5; ++ep) {
    env.set_task(3 * ep % env.task_count());
    const auto obs = env.reset(noise);
    mix(obs.data(), sizeof(float) * E::kObsDim);
    for (int t = 0; t < 200; ++t) {
      const auto r = env.step(random_action<E>(rng));
      mix(r.obs.data(), sizeof(float) * E::kObsDim);
      mix(&r.reward, sizeof r.reward);
    }
  }
  return h;
}

double total_mass(const mjModel* m) {
  double s = 0.0;
  for (int b = 0; b < m->nbody; ++b) s += m->body_mass[b];
  return s;
}

// q of the joint driven by `actuator` after env steps 1, 2, 5, 10 with the torso welded, no
// contacts and ctrl u on that actuator only (spec 4.6).
std::array<double, 4> joint_response(mj::Robot robot, int actuator, double u, int frame_skip) {
  mj::Sim sim(mj::welded_xml(mj::model_xml(robot)), "welded");
  const mjModel* m = sim.model();
  mjData* d = sim.data();
  const int qadr = m->jnt_qposadr[m->actuator_trnid[2 * actuator]];
  std::array<double, 4> out{};
  std::size_t k = 0;
  for (int t = 1; t <= 10; ++t) {
    d->ctrl[actuator] = u;
    sim.step(frame_skip);
    if (t == 1 || t == 2 || t == 5 || t == 10) out[k++] = d->qpos[qadr];
  }
  return out;
}

template <class E>
void check_zero_heap() {
  E env;
  csro::Rng rng(2, "mujoco-alloc", 0);
  UniformSource noise{&rng, draw_uniform};
  mju_user_malloc = counting_malloc;
  const std::uint64_t mj_before = g_mj_allocations.load();
  csro::test::AllocationCount count;
  for (int ep = 0; ep < 3; ++ep) {
    env.set_task((ep * 7) % env.task_count());
    env.reset(noise);
    for (int t = 0; t < 50; ++t) env.step(random_action<E>(rng));
  }
  const std::uint64_t news = count.delta();
  mju_user_malloc = nullptr;
  CHECK(news == 0);
  CHECK(g_mj_allocations.load() == mj_before);
}

}  // namespace

TEST_SUITE("unit") {
  TEST_CASE("mujoco models carry the spec masses and inertias") {
    // section 3 totals: cheetah settotalmass 14, hopper 15.82, walker 23.68, ant 0.91088,
    // humanoid 42.116
    const std::pair<mj::Robot, double> totals[] = {{mj::Robot::kHalfCheetah, 14.0},
                                                   {mj::Robot::kHopper, 15.82001},
                                                   {mj::Robot::kWalker2d, 23.67714},
                                                   {mj::Robot::kAnt, 0.91088},
                                                   {mj::Robot::kHumanoid, 42.116}};
    for (const auto& [robot, total] : totals) {
      CAPTURE(mj::model_name(robot));
      mj::Sim sim(mj::model_xml(robot), mj::model_name(robot));
      CHECK(total_mass(sim.model()) == doctest::Approx(total).epsilon(2e-5));
    }
    // per body against the planar tables (the numbers the Box2D/ODE ports are built from)
    const std::pair<mj::Robot, const ModelSpec*> planar[] = {{mj::Robot::kHalfCheetah, &kCheetah},
                                                             {mj::Robot::kHopper, &kHopper},
                                                             {mj::Robot::kWalker2d, &kWalker}};
    for (const auto& [robot, spec] : planar) {
      CAPTURE(spec->name);
      mj::Sim sim(mj::model_xml(robot), spec->name);
      const mjModel* m = sim.model();
      const mjData* d = sim.data();
      REQUIRE(m->nbody == spec->body_count + 1);
      for (int b = 1; b < m->nbody; ++b) {
        CAPTURE(b);
        const BodySpec& body = spec->bodies[static_cast<std::size_t>(b - 1)];
        CHECK(m->body_mass[b] == doctest::Approx(body.mass).epsilon(1e-5));
        CHECK(d->xipos[3 * b] == doctest::Approx(body.com_x).epsilon(1e-4).scale(1));
        CHECK(d->xipos[3 * b + 2] == doctest::Approx(body.com_z).epsilon(1e-4).scale(1));
        CHECK(d->xpos[3 * b + 2] == doctest::Approx(body.origin_z).epsilon(1e-6).scale(1));
        // I_yy: the cheetah torso's is principal 0 (it is not randomised); for every other body
        // principal 1, whose axis must be world y, since rand-params scales index 1
        const int principal = spec == &kCheetah && b == 1 ? 0 : 1;
        CHECK(m->body_inertia[3 * b + principal] == doctest::Approx(body.inertia).epsilon(1e-5));
        if (spec != &kCheetah) CHECK(std::abs(d->ximat[9 * b + 3 * 1 + 1]) == doctest::Approx(1.0));
      }
    }
  }

  TEST_CASE("mujoco models are the bytes of models/*.xml") {
    // embedded at build time (envs/mujoco/embed_models.cmake): a changed file is a changed model
    for (const mj::Robot robot : {mj::Robot::kHalfCheetah, mj::Robot::kHopper, mj::Robot::kWalker2d,
                                  mj::Robot::kAnt, mj::Robot::kHumanoid}) {
      const std::string path = std::string(CSRO_SOURCE_DIR) + "/envs/mujoco/models/" +
                               std::string(mj::model_name(robot)) + ".xml";
      CAPTURE(path);
      std::ifstream in(path, std::ios::binary);
      REQUIRE(in.good());
      std::stringstream text;
      text << in.rdbuf();
      CHECK(text.str() == mj::model_xml(robot));
      CHECK(mj::model_xml(robot).rfind(
                "<mujoco model=\"" + std::string(mj::model_name(robot)) + "\">", 0) == 0);
    }
  }

  TEST_CASE("mujoco bad models throw one clear error") {
    try {
      mj::Sim sim(
          "<mujoco><worldbody><geom type=\"capsule\" size=\"-1\"/><bogus/></worldbody></mujoco>",
          "broken");
      FAIL("expected csro::Error");
    } catch (const csro::Error& e) {
      CHECK(e.info().key == "env.mujoco.broken");
      CHECK(!e.info().found.empty());
    }
    // an engine error while compiling (mju_error, not the XML parser): a stack too small
    std::string tiny(mj::model_xml(mj::Robot::kHopper));
    tiny.replace(tiny.find("<worldbody>"), 11, "<size nstack=\"10\"/><worldbody>");
    CHECK_THROWS_AS(mj::Sim(tiny, "tiny"), csro::Error);
    // after a failure the loader still works (the error hook was put back)
    CHECK_NOTHROW(mj::Sim(mj::model_xml(mj::Robot::kHopper), "hopper"));
    CHECK((mju_user_error == nullptr));
  }

  TEST_CASE("mujoco cheetah rests at the reference pose") {
    // spec 4.5: settled by ~2.5 s at rootz -0.1324, rooty 0.0521, x -0.0123, 2 contacts
    mj::HalfCheetahVel env;
    for (int t = 0; t < 100; ++t) env.step(mj::HalfCheetahVel::Act::Zero());  // 5 s
    const mjData* d = env.sim().data();
    CHECK(std::abs(d->qpos[1] + 0.1324) < 5e-4);
    CHECK(std::abs(d->qpos[2] - 0.0521) < 5e-4);
    CHECK(std::abs(d->qpos[0] + 0.0123) < 5e-4);
    CHECK(d->ncon == 2);
  }

  TEST_CASE("mujoco hopper and walker fall at the reference steps") {
    // spec 4.5 (nominal model, qpos0, zero action): hopper done (|rooty| > 0.2) at env step 71 at
    // height 1.195, first floor contact between steps 5 and 10; walker done at 66 with rooty -1.05
    {
      mj::Sim sim(mj::model_xml(mj::Robot::kHopper), "hopper");
      mjData* d = sim.data();
      int done = -1, first_contact = -1;
      for (int t = 1; t <= 300 && done < 0; ++t) {
        sim.step(4);
        if (first_contact < 0 && d->ncon > 0) first_contact = t;
        if (!mj::HopperSpec::healthy(d->qpos, d->qvel)) done = t;
      }
      CHECK(done == 71);
      CHECK(first_contact >= 5);
      CHECK(first_contact <= 10);
      CHECK(std::abs(d->qpos[2]) > 0.2);
      CHECK(std::abs(d->qpos[1] - 1.195) < 1e-3);
    }
    {
      mj::Sim sim(mj::model_xml(mj::Robot::kWalker2d), "walker2d");
      mjData* d = sim.data();
      int done = -1;
      for (int t = 1; t <= 300 && done < 0; ++t) {
        sim.step(4);
        if (!mj::WalkerSpec::healthy(d->qpos, d->qvel)) done = t;
      }
      CHECK(done == 66);
      CHECK(std::abs(d->qpos[2] + 1.05) < 5e-3);  // the spec gives two decimals
    }
  }

  TEST_CASE("mujoco ant torso heights and humanoid fall match the reference") {
    // spec 4.5: ant torso z 0.772 (0.05 s), 0.582 (0.5 s), 0.554 (1 s), 0.530 (5 s), 0.472 (10 s)
    mj::AntGoal ant;
    const std::pair<int, double> heights[] = {
        {1, 0.772}, {10, 0.582}, {20, 0.554}, {100, 0.530}, {200, 0.472}};
    int t = 0;
    for (const auto& [step, z] : heights) {
      while (t < step) {
        ant.step(mj::AntGoal::Act::Zero());
        ++t;
      }
      CAPTURE(step);
      CHECK(std::abs(ant.sim().data()->qpos[2] - z) < 1e-3);
    }
    CHECK(ant.sim().data()->ncon == 4);  // the four ankles
    // humanoid: done (z < 1) at env step 40
    mj::HumanoidDir humanoid;
    int done = -1;
    for (int k = 1; k <= 200 && done < 0; ++k)
      if (humanoid.step(mj::HumanoidDir::Act::Zero()).terminated) done = k;
    CHECK(done == 40);
    CHECK(humanoid.sim().data()->qpos[2] < 1.0);
  }

  TEST_CASE("mujoco joint responses match the reference with the torso welded") {
    // spec 4.6: q after env steps 1, 2, 5, 10 (the table has 4 decimals; ours agree to 1e-4)
    struct Row {
      mj::Robot robot;
      int actuator;
      double u;
      int frame_skip;
      std::array<double, 4> q;
    };
    const Row rows[] = {
        {mj::Robot::kHalfCheetah, 0, 0.5, 5, {0.1261, 0.2675, 0.2694, 0.2553}},
        {mj::Robot::kHalfCheetah, 3, -0.5, 5, {-0.1573, -0.3519, -0.3707, -0.3344}},
        {mj::Robot::kHopper, 0, -0.5, 4, {-0.0020, -0.0072, -0.0430, -0.1677}},
        {mj::Robot::kHopper, 2, 0.5, 4, {0.0110, 0.0438, 0.2697, 0.8583}},
        {mj::Robot::kWalker2d, 0, -0.5, 4, {-0.0029, -0.0075, -0.0359, -0.1288}},
        {mj::Robot::kWalker2d, 2, 0.5, 4, {0.0955, 0.3704, 1.0189, 0.8156}},
        {mj::Robot::kAnt, 2, 0.5, 5, {0.0900, 0.3555, 0.5268, 0.5251}},
        {mj::Robot::kAnt, 3, 0.5, 5, {0.4618, 1.1246, 1.2252, 1.2232}},
        {mj::Robot::kHumanoid, 6, -0.2, 5, {-0.0615, -0.2074, -0.8123, -1.8063}},
        {mj::Robot::kHumanoid, 0, 0.2, 5, {0.0027, 0.0078, 0.0276, 0.0657}},
    };
    for (const Row& r : rows) {
      CAPTURE(mj::model_name(r.robot));
      CAPTURE(r.actuator);
      const std::array<double, 4> q = joint_response(r.robot, r.actuator, r.u, r.frame_skip);
      for (std::size_t k = 0; k < 4; ++k) {
        CAPTURE(k);
        CHECK(std::abs(q[k] - r.q[k]) <= 1.5e-4);
      }
    }
  }

  TEST_CASE("mujoco task families equal the other backends") {
    for (const TaskFamily family :
         {TaskFamily{.n_tasks = 40}, TaskFamily{.n_tasks = 13, .randomize = true, .seed = 1337}}) {
      const mj::HalfCheetahVel mc(family);
      const box2d::HalfCheetahVel bc(family);
      REQUIRE(mc.task_count() == bc.task_count());
      for (int k = 0; k < mc.task_count(); ++k) CHECK(mc.task_params(k)[0] == bc.task_params(k)[0]);
    }
    const TaskFamily rp{.n_tasks = 40, .seed = 1234};
    const mj::HopperRandParams mh(rp);
    const box2d::HopperRandParams bh(rp);
    const mj::WalkerRandParams mw(rp);
    const box2d::WalkerRandParams bw(rp);
    for (int t = 0; t < 40; ++t) {
      for (int i = 0; i < mj::HopperRandParams::kTaskParamDim; ++i)
        CHECK(mh.task_params(t)[i] == bh.task_params(t)[i]);
      for (int i = 0; i < mj::WalkerRandParams::kTaskParamDim; ++i)
        CHECK(mw.task_params(t)[i] == bw.task_params(t)[i]);
    }
    for (const TaskFamily family :
         {TaskFamily{.n_tasks = 40}, TaskFamily{.n_tasks = 9, .randomize = true, .seed = 1334}}) {
      const mj::AntGoal ant(family);
      const std::vector<float> goals = ant_goals(family);
      REQUIRE(ant.task_count() == family.n_tasks);
      for (int k = 0; k < family.n_tasks; ++k) {
        CHECK(ant.task_params(k)[0] == goals[2 * static_cast<std::size_t>(k)]);
        CHECK(ant.task_params(k)[1] == goals[2 * static_cast<std::size_t>(k) + 1]);
      }
      const mj::HumanoidDir humanoid(family);
      const std::vector<float> dirs = humanoid_directions(family);
      REQUIRE(humanoid.task_count() == family.n_tasks);
      for (int k = 0; k < family.n_tasks; ++k)
        CHECK(humanoid.task_params(k)[0] == dirs[static_cast<std::size_t>(k)]);
    }
    CHECK(mj::AntGoal(TaskFamily{.n_tasks = 40}).task_params(10)[1] ==
          doctest::Approx(2.0));  // phi = pi/2
  }

  TEST_CASE("mujoco rand params scale the nominal model in place") {
    mj::WalkerRandParams env(TaskFamily{.n_tasks = 5, .seed = 1234});
    const mjModel* m = env.sim().model();
    const mjModel* m0 = env.sim().nominal();
    for (const int task : {3, 1, 3}) {  // back to 3: scales apply to the nominal copy, not compound
      env.set_task(task);
      const PhysicsScale& s = env.task_scale(task);
      for (int b = 1; b < m->nbody; ++b) {
        const auto k = static_cast<std::size_t>(b - 1);
        CHECK(m->body_mass[b] == doctest::Approx(m0->body_mass[b] * s.mass[k]));
        CHECK(m->body_inertia[3 * b + 1] ==
              doctest::Approx(m0->body_inertia[3 * b + 1] * s.inertia[k]));
        CHECK(m->body_inertia[3 * b] == m0->body_inertia[3 * b]);
      }
      for (int j = 0; j < 6; ++j)
        CHECK(m->dof_damping[3 + j] ==
              doctest::Approx(m0->dof_damping[3 + j] * s.damping[static_cast<std::size_t>(j)]));
      CHECK(m->dof_damping[0] == 0.0);
      for (int g = 0; g < m->ngeom; ++g)
        CHECK(m->geom_friction[3 * g] ==
              doctest::Approx(m0->geom_friction[3 * g] * s.friction[static_cast<std::size_t>(g)]));
      CHECK(env.sim().data()->qpos[1] == 1.25);  // set_task puts the robot at qpos0
    }
    CHECK(m0->geom_friction[0] == doctest::Approx(0.7));      // floor
    CHECK(m0->geom_friction[3 * 7] == doctest::Approx(1.9));  // left foot
  }

  TEST_CASE("mujoco observation layout and state round trip") {
    csro::Rng rng(4, "mujoco-obs", 0);
    UniformSource noise{&rng, draw_uniform};
    {
      mj::HalfCheetahVel env;
      env.reset(noise);
      for (int t = 0; t < 3; ++t) env.step(random_action<mj::HalfCheetahVel>(rng));
      const auto obs = env.observe();
      const mjData* d = env.sim().data();
      for (int i = 0; i < 8; ++i) CHECK(obs[i] == static_cast<float>(d->qpos[i + 1]));
      for (int i = 0; i < 9; ++i) CHECK(obs[8 + i] == static_cast<float>(d->qvel[i]));
      CHECK(obs[18] == 0.0f);
      // the torso's xpos as gym reads it: (rootx, 0, 0.7 + rootz) up to the last substep's motion
      CHECK(std::abs(obs[17] - d->qpos[0]) < 0.05);
      CHECK(std::abs(obs[19] - (0.7 + d->qpos[1])) < 0.05);
      std::array<float, 9> q{}, v{};
      env.get_state(q, v);
      env.set_state(q, v);
      const auto again = env.observe();
      CHECK(again[19] == doctest::Approx(0.7f + q[1]).epsilon(1e-6));  // consistent after forward
      CHECK(again[17] == doctest::Approx(q[0]).epsilon(1e-6));
    }
    {
      mj::HopperRandParams env;
      const std::array<float, 6> q = {0.4f, 1.2f, 0.05f, -0.3f, -0.2f, 0.1f};
      const std::array<float, 6> v = {15.0f, -12.0f, 3.0f, -4.0f, 9.5f, -10.5f};
      env.set_state(q, v);
      const auto obs = env.observe();
      for (int i = 0; i < 5; ++i) CHECK(obs[i] == q[static_cast<std::size_t>(i + 1)]);
      const float clipped[6] = {10.0f, -10.0f, 3.0f, -4.0f, 9.5f, -10.0f};
      for (int i = 0; i < 6; ++i) CHECK(obs[5 + i] == clipped[i]);
    }
    {
      mj::AntGoal env;
      const auto obs = env.reset(noise);
      const mjData* d = env.sim().data();
      for (int i = 0; i < 15; ++i) CHECK(obs[i] == static_cast<float>(d->qpos[i]));
      for (int i = 0; i < 14; ++i) CHECK(obs[15 + i] == static_cast<float>(d->qvel[i]));
      CHECK(std::abs(obs[2] - 0.75f) <= 0.1f);
      CHECK(std::abs(obs[3] - 1.0f) <= 0.1f);  // the raw (noisy, unnormalised) quaternion
    }
    {
      mj::HumanoidDir env;
      env.reset(noise);
      mj::HumanoidDir::Act a;
      for (int i = 0; i < 17; ++i) a[i] = rng.uniform(-1.0f, 1.0f);
      a[0] = 2.0f;  // outside the box: clips to ctrl 0.4
      const auto obs = env.step(a).obs;
      const mjModel* m = env.sim().model();
      const mjData* d = env.sim().data();
      for (int i = 0; i < 22; ++i) CHECK(obs[i] == static_cast<float>(d->qpos[2 + i]));
      for (int i = 0; i < 23; ++i) CHECK(obs[22 + i] == static_cast<float>(d->qvel[i]));
      for (int i = 0; i < 140; ++i) CHECK(obs[45 + i] == static_cast<float>(d->cinert[i]));
      for (int i = 0; i < 84; ++i) CHECK(obs[185 + i] == static_cast<float>(d->cvel[i]));
      for (int i = 0; i < 10; ++i) CHECK(obs[45 + i] == 0.0f);  // the world's rows
      // qfrc_actuator = gear * ctrl at the actuated dofs, 0 on the free joint
      for (int i = 0; i < 6; ++i) CHECK(obs[269 + i] == 0.0f);
      CHECK(d->ctrl[0] == doctest::Approx(0.4));
      for (int u = 0; u < m->nu; ++u) {
        const int dof = m->jnt_dofadr[m->actuator_trnid[2 * u]];
        CHECK(obs[269 + dof] ==
              doctest::Approx(m->actuator_gear[6 * u] * d->ctrl[u]).epsilon(1e-5));
      }
      for (int i = 292; i < 376; ++i) CHECK(obs[i] == 0.0f);  // cfrc_ext: no mj_rnePostConstraint
    }
  }

  TEST_CASE("mujoco rewards follow the reference formulas") {
    csro::Rng rng(5, "mujoco-reward", 0);
    UniformSource noise{&rng, draw_uniform};
    {
      mj::HalfCheetahVel env;
      env.set_task(7);
      env.reset(noise);
      const double x_before = env.sim().data()->qpos[0];
      mj::HalfCheetahVel::Act a;
      a << 1.5f, -0.3f, 0.2f, -2.0f, 0.7f, 0.0f;  // out-of-box entries clip to +-1
      const auto r = env.step(a);
      const double v = (env.sim().data()->qpos[0] - x_before) / 0.05;
      const double expected =
          -std::abs(v - env.target_velocity()) - 0.05 * (1.0 + 0.09 + 0.04 + 1.0 + 0.49);
      CHECK(r.reward == doctest::Approx(expected).epsilon(1e-5));
      CHECK_FALSE(r.terminated);
    }
    {
      mj::HopperRandParams env;
      env.set_task(2);
      env.reset(noise);
      const double x_before = env.sim().data()->qpos[0];
      mj::HopperRandParams::Act a;
      a << 0.5f, -1.2f, 0.1f;
      const auto r = env.step(a);
      const double expected =
          (env.sim().data()->qpos[0] - x_before) / 0.016 + 1.0 - 1e-3 * (0.25 + 1.0 + 0.01);
      CHECK(r.reward == doctest::Approx(expected).epsilon(1e-5));
    }
    {
      mj::AntGoal env;
      env.set_task(5);
      env.reset(noise);
      mj::AntGoal::Act a = mj::AntGoal::Act::Constant(0.5f);
      const auto r = env.step(a);
      const mjData* d = env.sim().data();
      const auto g = env.task_params(5);
      const double expected =
          -(std::abs(d->xpos[3] - g[0]) + std::abs(d->xpos[4] - g[1])) - 0.1 * 8 * 0.25;
      CHECK(r.reward == doctest::Approx(expected).epsilon(1e-5));
    }
    {
      mj::HumanoidDir env;
      env.set_task(10);  // theta = pi / 2: the +y direction
      env.reset(noise);
      double before[2], after[2];
      env.mass_center(before);
      const auto r = env.step(mj::HumanoidDir::Act::Constant(0.5f));  // ctrl 0.2 each
      env.mass_center(after);
      const double expected = 0.25 * (after[1] - before[1]) / 0.003 - 0.1 * 17 * 0.04 + 5.0;
      CHECK(r.reward == doctest::Approx(expected).epsilon(1e-4));
      CHECK(env.task_params(10)[0] == doctest::Approx(std::numbers::pi / 2));
    }
  }

  TEST_CASE("mujoco termination rules") {
    double q[6] = {0.0, 1.25, 0.0, 0.0, 0.0, 0.0}, v[6] = {};
    CHECK(mj::HopperSpec::healthy(q, v));
    q[2] = 0.21;
    CHECK_FALSE(mj::HopperSpec::healthy(q, v));
    q[2] = 0.0;
    v[5] = 100.0;
    CHECK_FALSE(mj::HopperSpec::healthy(q, v));
    double w[9] = {0.0, 1.25, 0.0, 150.0, 0, 0, 0, 0, 0};
    CHECK(mj::WalkerSpec::healthy(w, w));
    w[1] = 0.79;
    CHECK_FALSE(mj::WalkerSpec::healthy(w, w));
    // the cheetah and ant run to the limit, the hopper falls under zero action
    csro::Rng rng(3, "mujoco-done", 0);
    UniformSource noise{&rng, draw_uniform};
    mj::HopperRandParams hopper;
    hopper.reset(noise);
    int t = 0;
    for (bool end = false; !end;) {
      const auto r = hopper.step(mj::HopperRandParams::Act::Zero());
      ++t;
      end = r.terminated || r.truncated;
      if (end) CHECK(r.terminated);
    }
    CHECK(t < 200);
    mj::AntGoal ant;
    ant.reset(noise);
    bool ended_early = false;
    for (int k = 1; k <= 200; ++k) {
      const auto r = ant.step(mj::AntGoal::Act::Zero());
      ended_early = ended_early || r.terminated || (r.truncated && k < 200);
      if (k == 200) CHECK(r.truncated);
    }
    CHECK_FALSE(ended_early);
  }

  TEST_CASE("mujoco rollouts are deterministic across instances") {
    auto same = [](auto tag) {
      using E = typename decltype(tag)::type;
      E a, b;
      return rollout_hash(a, 21) == rollout_hash(b, 21);
    };
    CHECK(same(std::type_identity<mj::HalfCheetahVel>{}));
    CHECK(same(std::type_identity<mj::HopperRandParams>{}));
    CHECK(same(std::type_identity<mj::WalkerRandParams>{}));
    CHECK(same(std::type_identity<mj::AntGoal>{}));
    CHECK(same(std::type_identity<mj::HumanoidDir>{}));
  }

  TEST_CASE("mujoco set_task reset and step allocate nothing") {
    {
      // the MuJoCo hook sees MuJoCo's allocations
      mju_user_malloc = counting_malloc;
      const std::uint64_t before = g_mj_allocations.load();
      void* p = mju_malloc(64);
      mju_free(p);
      mju_user_malloc = nullptr;
      REQUIRE(g_mj_allocations.load() == before + 1);
    }
    check_zero_heap<mj::HalfCheetahVel>();
    check_zero_heap<mj::HopperRandParams>();
    check_zero_heap<mj::WalkerRandParams>();
    check_zero_heap<mj::AntGoal>();
    check_zero_heap<mj::HumanoidDir>();
  }
}

#endif  // CSRO_HAVE_MUJOCO
