// Humanoid-Dir on ODE 0.16 (environments.md 2.4, 3.5, 4.2, 7.4): the engine-neutral task
// (envs/common/humanoid_dir.hpp) on ode::HumanoidRobot, the humanoid of task_robot3d.hpp; its
// numbers are here.
#pragma once

#include "envs/common/humanoid_dir.hpp"
#include "envs/env.hpp"
#include "envs/ode/task_robot3d.hpp"

namespace csro::envs {
extern template class HumanoidDirOn<ode::HumanoidRobot>;
}  // namespace csro::envs

namespace csro::envs::ode {

using HumanoidDir = HumanoidDirOn<HumanoidRobot>;
static_assert(PhysicsEnv<HumanoidDir>);
static_assert(HumanoidDir::kBackend == "ode");

}  // namespace csro::envs::ode
