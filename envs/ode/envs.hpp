// The ODE backend's environments, for the registry.
#pragma once

#include "envs/env.hpp"
#include "envs/ode/ant_goal.hpp"
#include "envs/ode/humanoid_dir.hpp"
#include "envs/ode/planar_envs.hpp"

namespace csro::envs::ode {
using Envs = TypeList<AntGoal, HumanoidDir, HalfCheetahVel, HopperRandParams, WalkerRandParams>;
}  // namespace csro::envs::ode
