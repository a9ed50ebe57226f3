// What the task templates (envs/planar/, envs/common/ant_goal.hpp, envs/common/humanoid_dir.hpp)
// ask of a backend's robot beyond get_state/set_state/step, with the defaults Box2D and ODE use.
#pragma once

namespace csro::envs {

namespace detail {
template <class Robot>
struct ScalarOf {
  using type = float;
};
template <class Robot>
requires requires {
  typename Robot::Scalar;
}
struct ScalarOf<Robot> {
  using type = typename Robot::Scalar;
};
}  // namespace detail

// The type a robot holds its generalized state in (Robot::Scalar, float by default). The tasks add
// reset noise and read the state for rewards and termination in it: MuJoCo's doubles take gym's
// float noise without rounding it back to float.
template <class Robot>
using RobotScalar = typename detail::ScalarOf<Robot>::type;

// Starts an episode at (qpos, qvel): Robot::reset where the backend tells gym's reset apart from
// a mid-episode set_state (MuJoCo: mj_resetData first, so time, controls and warm starts go too),
// set_state otherwise.
template <class Robot, class Qpos, class Qvel>
void start_episode(Robot& robot, const Qpos& qpos, const Qvel& qvel) noexcept {
  if constexpr (requires { robot.reset(qpos, qvel); })
    robot.reset(qpos, qvel);
  else
    robot.set_state(qpos, qvel);
}

}  // namespace csro::envs
