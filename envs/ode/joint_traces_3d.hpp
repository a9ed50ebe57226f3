// MuJoCo 2.2.2's joint-level reference traces of the ODE 3D robots (environments.md 4.6): one
// joint's angle after env steps 1, 2, 5 and 10 with the torso welded at its qpos0 height, contacts
// off and a constant action on one actuator. tests/envs/test_ode_3d.cpp checks the robots against
// them within `tolerance` (set from the gaps measured at the default sub-steps; the reasons are
// beside the test); perf's fidelity table reports the deviation of the sub-step counts it times.
#pragma once

#include <array>
#include <cstddef>

#include "envs/env.hpp"
#include "envs/ode/ode_robot3d.hpp"

namespace csro::envs::ode {

struct JointTrace3d {
  float z;  // torso height at qpos0
  int actuator, joint;
  float u;
  std::array<float, 4> mujoco;     // qpos[7 + joint] after env steps 1, 2, 5, 10
  std::array<float, 4> tolerance;  // the test's bound on |q - mujoco| (rad)
};

inline constexpr std::array<float, 4> kAntTolerance{0.02f, 0.06f, 0.035f, 0.035f};
inline constexpr JointTrace3d kAntHipTrace{
    0.75f, 2, 0, 0.5f, {0.0900f, 0.3555f, 0.5268f, 0.5251f}, kAntTolerance};
inline constexpr JointTrace3d kAntAnkleTrace{
    0.75f, 3, 1, 0.5f, {0.4618f, 1.1246f, 1.2252f, 1.2232f}, kAntTolerance};
inline constexpr JointTrace3d kHumanoidKneeTrace{
    1.4f, 6, 6, -0.5f, {-0.0615f, -0.2074f, -0.8123f, -1.8063f}, {0.025f, 0.05f, 0.05f, 0.05f}};
inline constexpr JointTrace3d kHumanoidAbdomenTrace{
    1.4f, 0, 1, 0.5f, {0.0027f, 0.0078f, 0.0276f, 0.0657f}, {0.0025f, 0.0025f, 0.0025f, 0.0025f}};

// The upright qpos0 pose at torso height z, at rest.
template <class E>
void set_qpos0(E& env, float z) {
  std::array<float, E::kQposDim> q{};
  std::array<float, E::kQvelDim> v{};
  q[2] = z;
  q[3] = 1.0f;
  env.set_state(q, v);
}

// The trace's joint angle on env E (AntGoal or HumanoidDir) built with `options` plus the welded
// torso and no contacts.
template <class E>
std::array<float, 4> joint_response(const JointTrace3d& trace, Robot3dOptions options = {}) {
  options.fixed_root = true;
  options.contacts = false;
  E env(TaskFamily{}, options);
  set_qpos0(env, trace.z);
  typename E::Act a = E::Act::Zero();
  a[trace.actuator] = trace.u;
  std::array<float, 4> out{};
  std::size_t k = 0;
  std::array<float, E::kQposDim> q{};
  std::array<float, E::kQvelDim> v{};
  for (int t = 1; t <= 10; ++t) {
    env.step(a);
    env.get_state(q, v);
    if (t == 1 || t == 2 || t == 5 || t == 10)
      out[k++] = q[static_cast<std::size_t>(7 + trace.joint)];
  }
  return out;
}

}  // namespace csro::envs::ode
