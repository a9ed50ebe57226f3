// The Box2D backend's environments, for the registry.
#pragma once

#include "envs/box2d/half_cheetah_vel.hpp"
#include "envs/box2d/hopper_rand_params.hpp"
#include "envs/box2d/walker_rand_params.hpp"
#include "envs/env.hpp"

namespace csro::envs::box2d {
using Envs = TypeList<HalfCheetahVel, HopperRandParams, WalkerRandParams>;
}  // namespace csro::envs::box2d
