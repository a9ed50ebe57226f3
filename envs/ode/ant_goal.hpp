// Ant-Goal on ODE 0.16 (environments.md 2.3, 3.4, 7.4): the engine-neutral task
// (envs/common/ant_goal.hpp) on ode::AntRobot, the ant of task_robot3d.hpp; its numbers are here.
#pragma once

#include "envs/common/ant_goal.hpp"
#include "envs/env.hpp"
#include "envs/ode/task_robot3d.hpp"

namespace csro::envs {
extern template class AntGoalOn<ode::AntRobot>;
}  // namespace csro::envs

namespace csro::envs::ode {

using AntGoal = AntGoalOn<AntRobot>;
static_assert(PhysicsEnv<AntGoal>);
static_assert(AntGoal::kBackend == "ode");

}  // namespace csro::envs::ode
