// Ant-Goal on MuJoCo 2.2.2: the engine-neutral task (envs/common/ant_goal.hpp) on
// mujoco::AntRobot (environments.md 2.3); the reward's torso position is xpos after the step and
// the contact cost's cfrc_ext stays 0 (no mj_rnePostConstraint), as gym reads them.
#pragma once

#include "envs/common/ant_goal.hpp"
#include "envs/env.hpp"
#include "envs/mujoco/robots.hpp"

namespace csro::envs {
extern template class AntGoalOn<mujoco::AntRobot>;
}  // namespace csro::envs

namespace csro::envs::mujoco {

class AntGoal final : public AntGoalOn<AntRobot> {
 public:
  using AntGoalOn::AntGoalOn;
  Sim& sim() noexcept { return robot().sim(); }
};
static_assert(PhysicsEnv<AntGoal>);
static_assert(AntGoal::kBackend == "mujoco");

}  // namespace csro::envs::mujoco
