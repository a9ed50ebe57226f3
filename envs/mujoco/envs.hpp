// The MuJoCo reference backend's environments, for the registry (compiled with CSRO_HAVE_MUJOCO).
#pragma once

#include "envs/env.hpp"
#include "envs/mujoco/ant_goal.hpp"
#include "envs/mujoco/half_cheetah_vel.hpp"
#include "envs/mujoco/hopper_rand_params.hpp"
#include "envs/mujoco/humanoid_dir.hpp"
#include "envs/mujoco/walker_rand_params.hpp"

namespace csro::envs::mujoco {
using Envs = TypeList<HalfCheetahVel, HopperRandParams, WalkerRandParams, AntGoal, HumanoidDir>;
}  // namespace csro::envs::mujoco
