// MuJoCo 2.2.2's joint-level reference traces of the planar robots (environments.md 4.6): one
// hinge's angle after env steps 1, 2, 5 and 10 with the torso welded, contacts off and a constant
// ctrl on that hinge alone. The Box2D and ODE tests check their robots against these rows (each
// with its own tolerance, beside the test), and perf's fidelity table reports the deviation of the
// cheaper physics settings it times.
#pragma once

#include <array>
#include <cstddef>

#include "envs/planar/planar_model.hpp"

namespace csro::envs {

inline constexpr std::array<int, 4> kTraceSteps{1, 2, 5, 10};

struct JointTrace {
  const ModelSpec* model;
  int joint;
  float u;
  std::array<float, 4> mujoco;  // q at kTraceSteps
};

// cheetah bthigh / fthigh, hopper thigh / foot, walker thigh / foot
inline constexpr std::array<JointTrace, 6> kJointTraces{{
    {&kCheetah, 0, 0.5f, {0.1261f, 0.2675f, 0.2694f, 0.2553f}},
    {&kCheetah, 3, -0.5f, {-0.1573f, -0.3519f, -0.3707f, -0.3344f}},
    {&kHopper, 0, -0.5f, {-0.0020f, -0.0072f, -0.0430f, -0.1677f}},
    {&kHopper, 2, 0.5f, {0.0110f, 0.0438f, 0.2697f, 0.8583f}},
    {&kWalker, 0, -0.5f, {-0.0029f, -0.0075f, -0.0359f, -0.1288f}},
    {&kWalker, 2, 0.5f, {0.0955f, 0.3704f, 1.0189f, 0.8156f}},
}};

// The trace's hinge angle on `Robot` (a Box2D or ODE PlanarRobot) built with `options` plus the
// welded torso and no contacts, at kTraceSteps.
template <class Robot>
std::array<float, 4> joint_response(const JointTrace& trace, typename Robot::Options options = {}) {
  const ModelSpec& m = *trace.model;
  options.fixed_root = true;
  options.contacts = false;
  Robot robot(m, options);
  std::array<float, kMaxDofs> qpos{}, qvel{};
  qpos[1] = m.bodies[0].origin_z - m.root_z_ref;
  const auto n = static_cast<std::size_t>(m.dof_count());
  robot.set_state({qpos.data(), n}, {qvel.data(), n});
  std::array<float, kMaxJoints> ctrl{};
  ctrl[static_cast<std::size_t>(trace.joint)] = trace.u;
  std::array<float, 4> out{};
  std::size_t k = 0;
  for (int t = 1; t <= kTraceSteps.back(); ++t) {
    robot.step({ctrl.data(), static_cast<std::size_t>(m.joint_count())});
    robot.get_state({qpos.data(), n}, {qvel.data(), n});
    if (t == kTraceSteps[k]) out[k++] = qpos[static_cast<std::size_t>(3 + trace.joint)];
  }
  return out;
}

}  // namespace csro::envs
