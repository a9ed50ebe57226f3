// The ODE 3D robots (envs/ode: Ant-Goal, Humanoid-Dir): MuJoCo reference traces (environments.md
// 4.5-4.6), hinge signs, state round trip, observation layout, rewards, termination, no heap use
// (ODE's own allocator included) and determinism.
#include <algorithm>
#include <array>
#include <atomic>
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <numbers>
#include <optional>

#include <doctest/doctest.h>
#include <ode/ode.h>

#include "engine/core/rng.hpp"
#include "envs/ode/ant_goal.hpp"
#include "envs/ode/humanoid_dir.hpp"
#include "envs/ode/joint_traces_3d.hpp"
#include "tests/support/alloc_counter.hpp"

namespace {

using namespace csro::envs;
using namespace csro::envs::ode;

// ODE takes its heap through dAlloc/dRealloc/dFree (and class operator new -> dAlloc), which the
// global operator new counter cannot see; these handlers count it and forward to the C heap.
std::atomic<std::uint64_t> g_ode_allocations{0};
void* counting_alloc(dsizeint size) {
  g_ode_allocations.fetch_add(1, std::memory_order_relaxed);
  return std::malloc(size);
}
void* counting_realloc(void* p, dsizeint, dsizeint size) {
  g_ode_allocations.fetch_add(1, std::memory_order_relaxed);
  return std::realloc(p, size);
}
void counting_free(void* p, dsizeint) {
  std::free(p);
}

struct OdeAllocHook {
  OdeAllocHook() {
    dSetAllocHandler(counting_alloc);
    dSetReallocHandler(counting_realloc);
    dSetFreeHandler(counting_free);
  }
  ~OdeAllocHook() {
    dSetAllocHandler(nullptr);
    dSetReallocHandler(nullptr);
    dSetFreeHandler(nullptr);
  }
};

float draw_uniform(void* state) {
  return static_cast<csro::Rng*>(state)->uniform();
}

struct Hash {
  std::uint64_t h = 0xcbf29ce484222325ull;
  void mix(const void* p, std::size_t n) {
    const auto* b = static_cast<const unsigned char*>(p);
    for (std::size_t i = 0; i < n; ++i) h = (h ^ b[i]) * 0x100000001b3ull;
  }
};

template <class E>
typename E::Act random_action(csro::Rng& rng) {
  typename E::Act a;
  for (int i = 0; i < E::kActDim; ++i) a[i] = rng.uniform(-1.0f, 1.0f);
  return a;
}

// `steps` random-action steps from (task, seed), resetting on done; hashes every obs and reward.
template <class E>
std::uint64_t rollout_hash(E& env, std::uint64_t seed, int steps) {
  csro::Rng rng(seed, "ode3d-test", 0);
  UniformSource noise{&rng, draw_uniform};
  env.set_task(3);
  Hash h;
  auto obs = env.reset(noise);
  h.mix(obs.data(), sizeof(float) * E::kObsDim);
  for (int t = 0; t < steps; ++t) {
    const auto r = env.step(random_action<E>(rng));
    h.mix(r.obs.data(), sizeof(float) * E::kObsDim);
    h.mix(&r.reward, sizeof r.reward);
    if (r.terminated || r.truncated) {
      obs = env.reset(noise);
      h.mix(obs.data(), sizeof(float) * E::kObsDim);
    }
  }
  return h.h;
}

}  // namespace

TEST_SUITE("unit") {
  TEST_CASE("ode 3d hinge sign and torque sign") {
    // spec 7.4: rotate the child by +0.1 rad about the axis, expect +0.1; the hinge torque
    // turns body1 (the child) positively about the axis
    dWorldID w = dWorldCreate();
    dBodyID parent = dBodyCreate(w), child = dBodyCreate(w);
    dBodySetPosition(child, 1.0, 0.0, 0.0);
    dJointID j = dJointCreateHinge(w, nullptr);
    dJointAttach(j, child, parent);
    dJointSetHingeAnchor(j, 0.5, 0.0, 0.0);
    dJointSetHingeAxis(j, 0.0, 0.0, 1.0);
    dQuaternion q;
    dQFromAxisAndAngle(q, 0.0, 0.0, 1.0, 0.1);
    dBodySetQuaternion(child, q);
    CHECK(dJointGetHingeAngle(j) == doctest::Approx(0.1).epsilon(1e-9));
    dJointAddHingeTorque(j, 2.0);
    CHECK(dBodyGetTorque(child)[2] == doctest::Approx(2.0));
    CHECK(dBodyGetTorque(parent)[2] == doctest::Approx(-2.0));
    dWorldDestroy(w);

    // and through the env: set_state with a joint angle puts the child there
    AntGoal ant;
    std::array<float, 15> qp{};
    std::array<float, 14> qv{};
    qp[2] = 0.75f;
    qp[3] = 1.0f;
    qp[8] = 0.6f;  // ankle_1 in its range [30, 70] deg: the shin tip goes down
    ant.set_state(qp, qv);
    double com[3], I[6], om[3], vc[3];
    ant.robot().mj_body_kinematics(3, com, I, om, vc);                 // leg 1's shin
    CHECK(std::abs(com[2] - (0.75 - 0.2828 * std::sin(0.6))) < 1e-4);  // the shin's COM is mid-shin
  }

  TEST_CASE("ode 3d ant falls as MuJoCo does") {
    // spec 4.5, qpos0 and zero action: MuJoCo torso z 0.772 (t 0.05), 0.582 (0.5 s), 0.554 (1 s),
    // 0.530 (5 s), 4 ankle contacts. The first 0.05 s is the soft ankle stop snapping the legs
    // into range with no contact: ours is 4 mm lower (at 8 sub-steps; 1.4 mm at 20). Later
    // MuJoCo's soft friction lets the feet creep outward and the torso keeps sinking (it reaches
    // 0.472 at 10 s); ODE's friction pyramid holds the feet where they land, so ours stays at the
    // landing height (0.584 at our 8 sub-steps, 0.59-0.61 over 10 to 20). Accept 6 mm at 0.05 s,
    // 2 cm at 0.5 s, 4.5 cm at 1 s and 7 cm at 5 s, and demand 4 contacts.
    AntGoal env;
    set_qpos0(env, 0.75f);
    std::array<float, 15> q{};
    std::array<float, 14> v{};
    const AntGoal::Act zero = AntGoal::Act::Zero();
    const std::array<std::pair<int, float>, 4> ref = {
        {{1, 0.772f}, {10, 0.582f}, {20, 0.554f}, {100, 0.530f}}};
    const float tol[4] = {0.006f, 0.02f, 0.045f, 0.07f};
    int t = 0;
    for (std::size_t k = 0; k < ref.size(); ++k) {
      while (t < ref[k].first) {
        env.step(zero);
        ++t;
      }
      env.get_state(q, v);
      CAPTURE(t);
      CHECK(std::abs(q[2] - ref[k].second) < tol[k]);
    }
    CHECK(env.robot().contact_count() == 4);
    CHECK(std::abs(q[0]) < 1e-3f);  // symmetric: no drift
    CHECK(std::abs(q[1]) < 1e-3f);
  }

  TEST_CASE("ode 3d humanoid falls as MuJoCo does") {
    // spec 4.5: qpos0, zero action, done (z < 1) at env step 40 in MuJoCo. The fall is the
    // knees buckling under the springs and gravity; ours is done at 41 (measured). Accept 36..44
    // (one env step is 15 ms; the contact model differs, spec 7.6).
    HumanoidDir env;
    set_qpos0(env, 1.4f);
    const HumanoidDir::Act zero = HumanoidDir::Act::Zero();
    int done_at = 0;
    for (int t = 1; t <= 80 && done_at == 0; ++t) {
      const auto r = env.step(zero);
      CHECK(std::isfinite(r.reward));
      if (r.terminated) {
        done_at = t;
        CHECK(r.obs[0] < 1.0f);
        CHECK(!r.truncated);
      }
    }
    CHECK(done_at >= 36);
    CHECK(done_at <= 44);
    double m = 0.0;
    for (int b = 0; b < HumanoidDir::kBodies; ++b) m += env.robot().mj_mass(b);
    CHECK(m == doctest::Approx(42.116).epsilon(1e-4));  // spec 3.5
  }

  TEST_CASE("ode 3d joint-level responses match MuJoCo") {
    // spec 4.6: torso welded, contacts off, one actuator at u; absolute tolerances in rad, set
    // from the measured gaps (README_3d.md) with some room. Ant: the joints are armature-dominated
    // (I ~ 1, d = 1, tau = 75), and at our 8 sub-steps of 6.25 ms semi-implicit Euler runs the
    // free swing ahead of MuJoCo's RK4 by about one sub-step: hip +0.011 at step 1, +0.020 at
    // step 2 (+0.004 / +0.008 at 20 sub-steps); the ankle, snapped into range by its stop,
    // lags by 0.014 and 0.050. At the stop ODE's ERP/CFM (from MuJoCo's solref, spec 7.4) lets
    // the joint overshoot ~0.03 rad where MuJoCo's impedance (which also scales the pushing
    // torque by 1 - d) holds it to ~0.003, so steps 5 and 10 are 0.029 off. Humanoid
    // knee: starts 2 deg outside its stop like MuJoCo, and the different stop model shows most in
    // the first step (0.017 of 0.06); later the swing agrees to 0.04 (2-5%). abdomen_y (against
    // its spring, the whole lower body attached) agrees to 1.5e-3.
    auto check = [](const JointTrace3d& trace, const std::array<float, 4>& q) {
      CAPTURE(trace.joint);
      for (std::size_t k = 0; k < 4; ++k) {
        CAPTURE(k);
        CHECK(std::abs(q[k] - trace.mujoco[k]) < trace.tolerance[k]);
      }
    };
    check(kAntHipTrace, joint_response<AntGoal>(kAntHipTrace));
    check(kAntAnkleTrace, joint_response<AntGoal>(kAntAnkleTrace));
    check(kHumanoidKneeTrace, joint_response<HumanoidDir>(kHumanoidKneeTrace));
    check(kHumanoidAbdomenTrace, joint_response<HumanoidDir>(kHumanoidAbdomenTrace));
  }

  TEST_CASE("ode 3d ant: the armature resists the joints, not the torso") {
    // MuJoCo's armature (a = 1 on every ant hinge, ~1000x the links' own inertia) lives in joint
    // space. Lumped into the links instead (spec 7.3 B), it turns every hip torque mostly into
    // torso yaw, and the ant skates off under random actions. Uniform random actions from qpos0,
    // 8 sequences of 200 steps: MuJoCo 2.2.2 ends 2.0 m from the start on average, its torso yaw
    // rate peaks at 8.1 rad/s; ours (Armature::joint) 3.0 m and 6.4 rad/s; lumped 13.6 m and
    // 24.5 rad/s (README_3d.md, "Armature").
    struct Travel {
      double distance = 0.0, peak_yaw_rate = 0.0;
    };
    auto travel = [](std::optional<Armature> armature) {
      Robot3dOptions opt;
      opt.armature = armature;
      AntGoal env(TaskFamily{}, opt);
      Travel out;
      for (int seq = 0; seq < 8; ++seq) {
        set_qpos0(env, 0.75f);
        csro::Rng rng(static_cast<std::uint64_t>(100 + seq), "probe-act", 0);
        std::array<float, 15> q{};
        std::array<float, 14> v{};
        for (int t = 0; t < 200; ++t) {
          env.step(random_action<AntGoal>(rng));
          env.get_state(q, v);
          out.peak_yaw_rate = std::max(out.peak_yaw_rate, static_cast<double>(std::abs(v[5])));
        }
        out.distance += std::hypot(q[0], q[1]) / 8.0;
      }
      return out;
    };
    const Travel joint = travel(std::nullopt);
    const Travel lumped = travel(Armature::lumped);
    CAPTURE(joint.distance);
    CAPTURE(joint.peak_yaw_rate);
    CHECK(joint.distance < 4.5);
    CHECK(joint.peak_yaw_rate < 12.0);
    // the test can tell the two models apart
    CHECK(lumped.distance > 8.0);
    CHECK(lumped.peak_yaw_rate > 15.0);
  }

  TEST_CASE("ode 3d state round trip") {
    csro::Rng rng(5, "ode3d-state", 0);
    auto check = [&](auto& env, float z) {
      using E = std::remove_reference_t<decltype(env)>;
      std::array<float, E::kQposDim> q{}, q2{};
      std::array<float, E::kQvelDim> v{}, v2{};
      q[2] = z;
      for (std::size_t i = 3; i < q.size(); ++i) q[i] = rng.uniform(-0.3f, 0.3f);
      q[0] = 0.4f, q[1] = -0.2f, q[3] = 1.0f;
      const float n = std::sqrt(q[3] * q[3] + q[4] * q[4] + q[5] * q[5] + q[6] * q[6]);
      for (int i = 3; i < 7; ++i) q[static_cast<std::size_t>(i)] /= n;
      for (float& x : v) x = rng.uniform(-1.0f, 1.0f);
      env.set_state(q, v);
      env.get_state(q2, v2);
      for (std::size_t i = 0; i < q.size(); ++i)
        CHECK(q2[i] == doctest::Approx(q[i]).epsilon(1e-5));
      for (std::size_t i = 0; i < v.size(); ++i)
        CHECK(v2[i] == doctest::Approx(v[i]).epsilon(1e-5));
    };
    AntGoal ant;
    HumanoidDir humanoid;
    check(ant, 0.9f);
    check(humanoid, 1.5f);
  }

  TEST_CASE("ode 3d observation layout and rewards") {
    csro::Rng rng(6, "ode3d-obs", 0);
    UniformSource noise{&rng, draw_uniform};
    {
      AntGoal env;
      env.set_task(7);
      const auto obs = env.reset(noise);
      std::array<float, 15> q{};
      std::array<float, 14> v{};
      env.get_state(q, v);
      for (int i = 0; i < 15; ++i) CHECK(obs[i] == q[static_cast<std::size_t>(i)]);
      for (int i = 0; i < 14; ++i) CHECK(obs[15 + i] == v[static_cast<std::size_t>(i)]);
      CHECK(std::abs(obs[2] - 0.75f) <= 0.1f);
      const float qn = obs[3] * obs[3] + obs[4] * obs[4] + obs[5] * obs[5] + obs[6] * obs[6];
      CHECK(qn == doctest::Approx(1.0f).epsilon(1e-5));  // noisy quaternion normalised
      // reward: -L1(torso origin after the step, goal) - 0.1 sum(a^2), actions clipped to [-1, 1]
      AntGoal::Act a;
      for (int i = 0; i < 8; ++i) a[i] = 0.3f * static_cast<float>(i) - 1.0f;  // last ones > 1
      const auto r = env.step(a);
      double sq = 0.0;
      for (int i = 0; i < 8; ++i) sq += std::pow(std::min(1.0, static_cast<double>(a[i])), 2.0);
      const auto g = env.task_params(7);
      CHECK(g[0] == doctest::Approx(2.0 * std::cos(2.0 * std::numbers::pi * 7 / 40)).epsilon(1e-6));
      const double expect = -(std::abs(r.obs[0] - g[0]) + std::abs(r.obs[1] - g[1])) - 0.1 * sq;
      CHECK(r.reward == doctest::Approx(expect).epsilon(1e-5));
      CHECK(!r.terminated);
    }
    {
      HumanoidDir env;
      env.set_task(10);  // theta = pi / 2: +y
      const auto obs = env.reset(noise);
      std::array<float, 24> q{};
      std::array<float, 23> v{};
      env.get_state(q, v);
      for (int i = 0; i < 22; ++i) CHECK(obs[i] == q[static_cast<std::size_t>(i + 2)]);
      for (int i = 0; i < 23; ++i) CHECK(obs[22 + i] == v[static_cast<std::size_t>(i)]);
      for (int k = 0; k < 10; ++k) CHECK(obs[45 + k] == 0.0f);  // the world's cinert row
      for (int k = 0; k < 6; ++k) CHECK(obs[185 + k] == 0.0f);  // and cvel row
      for (int k = 292; k < 376; ++k) CHECK(obs[k] == 0.0f);    // cfrc_ext (CSRO parity)
      // cinert masses (last of each row) sum to the robot's mass; the m d columns sum to zero
      double m = 0.0, md[3] = {0, 0, 0};
      for (int b = 1; b <= 13; ++b) {
        m += obs[45 + 10 * b + 9];
        for (int k = 0; k < 3; ++k) md[k] += obs[45 + 10 * b + 6 + k];
      }
      CHECK(m == doctest::Approx(42.116).epsilon(1e-4));
      for (double x : md) CHECK(std::abs(x) < 1e-4);
      // torso cinert mass is 8.907 (spec 3.5); its cvel omega = the free joint's world omega
      CHECK(obs[45 + 10 + 9] == doctest::Approx(8.90746).epsilon(1e-4));
      HumanoidDir::Act a = HumanoidDir::Act::Zero();
      a[0] = 0.5f;   // abdomen_y: ctrl 0.2, gear 100 on dof 6 + 1
      a[6] = -2.0f;  // right_knee: clipped to -0.4, gear 200 on dof 6 + 6
      double before[3], after[3];
      env.robot().mass_center(before);
      const auto r = env.step(a);
      env.robot().mass_center(after);
      CHECK(r.obs[269 + 7] == doctest::Approx(20.0f).epsilon(1e-5));
      CHECK(r.obs[269 + 12] == doctest::Approx(-80.0f).epsilon(1e-5));
      CHECK(r.obs[269 + 6] == doctest::Approx(0.0f));  // abdomen_z
      for (int k = 0; k < 6; ++k) CHECK(r.obs[269 + k] == 0.0f);
      const double progress = (after[0] - before[0]) * std::cos(std::numbers::pi / 2) +
                              (after[1] - before[1]) * std::sin(std::numbers::pi / 2);
      const double expect = 0.25 * progress / 0.003 - 0.1 * (0.2 * 0.2 + 0.4 * 0.4) + 5.0;
      CHECK(r.reward == doctest::Approx(expect).epsilon(1e-5));
      // z above 2 ends the episode too
      std::array<float, 24> hq{};
      std::array<float, 23> hv{};
      hq[2] = 2.5f;
      hq[3] = 1.0f;
      env.set_state(hq, hv);
      CHECK(env.step(HumanoidDir::Act::Zero()).terminated);
    }
  }

  TEST_CASE("ode 3d set_task reset and step allocate nothing") {
    OdeAllocHook hook;
    const std::uint64_t before = g_ode_allocations.load();
    AntGoal ant;
    HumanoidDir humanoid;
    REQUIRE(g_ode_allocations.load() > before);  // the hook sees ODE's heap
    csro::Rng rng(4, "ode3d-alloc", 0);
    UniformSource noise{&rng, draw_uniform};
    auto churn = [&](auto& env, int episodes) {
      using E = std::remove_reference_t<decltype(env)>;
      for (int ep = 0; ep < episodes; ++ep) {
        env.set_task(ep % env.task_count());
        env.reset(noise);
        for (int t = 0; t < E::kMaxSteps; ++t) {
          auto a = random_action<E>(rng);
          if (ep % 2) a = a.cwiseSign();  // bang-bang: flips, limit hits, many contacts
          const auto r = env.step(a);
          if (r.terminated) break;
        }
      }
    };
    const std::uint64_t ode_before = g_ode_allocations.load();
    csro::test::AllocationCount count;
    churn(ant, 6);
    churn(humanoid, 12);
    CHECK(count.delta() == 0);
    CHECK(g_ode_allocations.load() - ode_before == 0);
  }

  TEST_CASE("ode 3d rollouts are deterministic") {
    AntGoal a1, a2;
    const std::uint64_t h1 = rollout_hash(a1, 9, 1000);
    CHECK(h1 == rollout_hash(a2, 9, 1000));
    CHECK(h1 != rollout_hash(a1, 10, 1000));
    HumanoidDir b1, b2;
    const std::uint64_t g1 = rollout_hash(b1, 9, 1000);
    CHECK(g1 == rollout_hash(b2, 9, 1000));
    // and a used env replays the same bytes after a reset (no state carried between episodes)
    CHECK(rollout_hash(b1, 9, 1000) == g1);
  }
}
